// The data a service may read: the files under its roots, and nothing else.
//
// A dataset's name is its path relative to its root with '/' separators
// ("series/volume--C00--T84.tif"); with several roots, each name starts with its root's
// own name ("data/stack.tif", "more/stack.tif"; a duplicate root name gets "-2", "-3").
// A root that is a file is named by its file name. Names are what clients see; absolute
// paths never leave the server.
//
// Resolve() is the one gate from a client's name to a path: it refuses empty names,
// absolute paths, "." and ".." components, backslashes and NUL bytes, and any name whose
// real path (symlinks followed) lies outside the real path of its root.
#pragma once

#include <string>
#include <vector>

namespace fluoray::serve {

class DataRoots {
  public:
    // Throws fluoray::Error naming a root that does not exist.
    explicit DataRoots(const std::vector<std::string> &roots);

    // The real path of the file a name stands for. Throws ApiError: 400 for a malformed
    // name, 403 for a name leading out of its root, 404 for a missing file.
    // `field` names the parameter in the error.
    std::string Resolve(const std::string &name, const std::string &field = "dataset") const;

    // The name of a real path under a root; "" when it lies under none.
    std::string NameOf(const std::string &path) const;

    // Every data file under the roots (formats ReadDataset knows, by io/format.h's
    // detection), a time series once (by its first member), sorted by name. Symlinks
    // that lead out of a root are skipped. At most `limit` files.
    std::vector<std::string> List(size_t limit = 10000) const;

  private:
    struct Root {
        std::string name;  // "" for a single folder root
        std::string real;  // canonical path
        bool isFile = false;
    };
    std::vector<Root> roots_;
};

// True when `path` is `dir` or lies inside it (both canonical).
bool PathWithin(const std::string &path, const std::string &dir);

}  // namespace fluoray::serve
