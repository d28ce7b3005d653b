#include "serve/data_roots.h"

#include <filesystem>

#include <gtest/gtest.h>

#include "serve/http_message.h"
#include "serve/serve_test_util.h"

namespace fluoray::serve {
namespace {

using testing::TempDir;
namespace fs = std::filesystem;

int StatusOf(const DataRoots &roots, const std::string &name) {
    try {
        roots.Resolve(name);
        return 200;
    } catch (const ApiError &e) {
        EXPECT_EQ(e.Field(), "dataset");
        return e.Status();
    }
}

TEST(DataRoots, ResolvesNamesInsideTheRootOnly) {
    TempDir dir, outside;
    testing::WriteBall(dir / "data/a.nrrd");
    testing::WriteBall(dir / "data/sub/b.nrrd");
    testing::WriteBall(outside / "secret.nrrd");
    fs::create_symlink(outside / "secret.nrrd", dir / "data/link-out.nrrd");
    fs::create_symlink(dir / "data/a.nrrd", dir / "data/link-in.nrrd");
    fs::create_directory_symlink(outside.Path(), dir / "data/dir-out");
    DataRoots roots({dir / "data"});

    EXPECT_EQ(roots.Resolve("a.nrrd"), fs::canonical(dir / "data/a.nrrd").string());
    EXPECT_EQ(roots.Resolve("sub/b.nrrd"), fs::canonical(dir / "data/sub/b.nrrd").string());
    EXPECT_EQ(StatusOf(roots, "link-in.nrrd"), 200);  // a symlink that stays inside
    EXPECT_EQ(
        StatusOf(roots, "../" + fs::path(outside.Path()).filename().string() + "/secret.nrrd"),
        403);
    EXPECT_EQ(StatusOf(roots, "sub/../a.nrrd"), 403);
    EXPECT_EQ(StatusOf(roots, outside / "secret.nrrd"), 403);  // absolute
    EXPECT_EQ(StatusOf(roots, "link-out.nrrd"), 403);
    EXPECT_EQ(StatusOf(roots, "dir-out/secret.nrrd"), 403);
    EXPECT_EQ(StatusOf(roots, "missing.nrrd"), 404);
    EXPECT_EQ(StatusOf(roots, "sub"), 404);  // a folder is not a dataset
    EXPECT_EQ(StatusOf(roots, ""), 400);
    EXPECT_EQ(StatusOf(roots, "./a.nrrd"), 400);
    EXPECT_EQ(StatusOf(roots, "sub//b.nrrd"), 400);
    EXPECT_EQ(StatusOf(roots, "a\\..\\b"), 400);
    EXPECT_EQ(StatusOf(roots, std::string("a.nrrd\0x", 8)), 400);
}

TEST(DataRoots, ListsDataFilesByRelativeNameAndSeriesOnce) {
    TempDir dir;
    testing::WriteBall(dir / "data/a.nrrd");
    testing::WriteBall(dir / "data/t/vol_T001.nrrd");
    testing::WriteBall(dir / "data/t/vol_T002.nrrd");
    { std::ofstream(dir / "data/notes.txt") << "not a volume"; }
    DataRoots roots({dir / "data"});
    std::vector<std::string> names = roots.List();
    EXPECT_EQ(names, (std::vector<std::string>{"a.nrrd", "t/vol_T001.nrrd"}));
    for (const std::string &n : names) EXPECT_NE(n.front(), '/');
}

TEST(DataRoots, SeveralRootsArePrefixedByTheirNames) {
    TempDir dir;
    testing::WriteBall(dir / "one/a.nrrd");
    testing::WriteBall(dir / "two/a.nrrd");
    testing::WriteBall(dir / "single.nrrd");
    DataRoots roots({dir / "one", dir / "two", dir / "single.nrrd"});
    EXPECT_EQ(roots.List(), (std::vector<std::string>{"one/a.nrrd", "single.nrrd", "two/a.nrrd"}));
    EXPECT_EQ(roots.Resolve("two/a.nrrd"), fs::canonical(dir / "two/a.nrrd").string());
    EXPECT_EQ(roots.NameOf(fs::canonical(dir / "one/a.nrrd").string()), "one/a.nrrd");
    EXPECT_EQ(StatusOf(roots, "three/a.nrrd"), 404);
}

TEST(DataRoots, PathWithinComparesWholeComponents) {
    EXPECT_TRUE(PathWithin("/data/a", "/data"));
    EXPECT_TRUE(PathWithin("/data", "/data"));
    EXPECT_FALSE(PathWithin("/database/a", "/data"));
    EXPECT_TRUE(PathWithin("/x", "/"));
}

}  // namespace
}  // namespace fluoray::serve
