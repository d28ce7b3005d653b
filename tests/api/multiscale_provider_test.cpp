// Both providers over a multiresolution file: the level each frame reads follows the
// level-of-detail rule for the frame's view (image size, zoom), a forced level wins,
// and the image of the chosen level equals the image of that level read on its own;
// a store's series (bioformats2raw) each follow their own levels in one scene.
#include <cstring>

#include <gtest/gtest.h>

#include "api/dataset_provider.h"
#include "api/default_scene.h"
#include "api/lazy_provider.h"
#include "api/level_of_detail.h"
#include "api/open_scene.h"
#include "io/zarr_writer.h"
#include "render/brick_cache.h"

namespace fluoray {
namespace {

using namespace fluoray::testing;

// The voxel at (x, y, z) of level l of image `offset`.
uint64_t PyramidValue(const std::vector<int64_t> &i, int l, int offset) {
    return uint64_t((i[0] * 20 + i[1] * 3 + i[2] * 2 + 60 * l + offset) % 256);
}

// 64 x 64 x 8 voxels of 1 um at level 0, halved in x and y levels - 1 times (scales 1, 2,
// 4), values PyramidValue(offset).
std::string WritePyramid(const std::string &img, int levels = 3, int offset = 0) {
    const nlohmann::json axes =
        nlohmann::json::array({{{"name", "z"}, {"type", "space"}, {"unit", "micrometer"}},
                               {{"name", "y"}, {"type", "space"}, {"unit", "micrometer"}},
                               {{"name", "x"}, {"type", "space"}, {"unit", "micrometer"}}});
    std::vector<std::string> paths;
    std::vector<std::vector<double>> scales;
    for (int l = 0; l < levels; ++l) {
        ZarrSpec s;
        s.codec = "zlib";
        s.shape = {8, 64 >> l, 64 >> l};
        s.chunks = {4, 16, 16};
        WriteZarrArray(
            img + "/" + std::to_string(l), s,
            [l, offset](const std::vector<int64_t> &i) { return PyramidValue(i, l, offset); });
        paths.push_back(std::to_string(l));
        scales.push_back({1.0, double(1 << l), double(1 << l)});
    }
    WriteOmeZarrGroup(img, axes, paths, scales);
    return img;
}

std::string WritePyramid(const TempDir &dir) {
    return WritePyramid(dir / "pyr.zarr");
}

Scene SceneOf(VolumeProvider &p, const std::string &img, int pixels, double zoom) {
    Scene scene = DefaultScene({img}, {p.Info(img)});
    scene.width = scene.height = pixels;
    scene.camera.settings.zoom = zoom;
    return scene;
}

TEST(MultiscaleProvider, TheFrameReadsTheLevelOfOnePixel) {
    TempDir dir;
    const std::string img = WritePyramid(dir);
    DatasetProvider p;
    // Info reads the header: level 0's size, every level listed.
    EXPECT_EQ(p.Info(img).size, glm::ivec3(64, 64, 8));
    EXPECT_EQ(p.Info(img).levels.size(), 3u);
    EXPECT_EQ(p.LevelOf(img), -1);
    // 64 um fill 16, 32, 64 pixels: 4, 2, 1 um per pixel, levels 2, 1, 0.
    const std::pair<int, int> cases[] = {{16, 2}, {32, 1}, {64, 0}, {8, 2}};
    for (const auto &[pixels, level] : cases) {
        RenderScene(SceneOf(p, img, pixels, 1.0), p);
        EXPECT_EQ(p.LevelOf(img), level) << pixels << " pixels";
    }
    // Zooming 4x into the 16-pixel view: 1 um per pixel, level 0.
    RenderScene(SceneOf(p, img, 16, 4.0), p);
    EXPECT_EQ(p.LevelOf(img), 0);
}

TEST(MultiscaleProvider, ChosenLevelRendersAsThatLevelAlone) {
    TempDir dir;
    const std::string img = WritePyramid(dir);
    DatasetProvider automatic;
    const Image a = RenderScene(SceneOf(automatic, img, 16, 1.0), automatic);
    ASSERT_EQ(automatic.LevelOf(img), 2);
    ReadOptions forced;
    forced.level = 2;
    DatasetProvider two(forced);
    EXPECT_EQ(two.Info(img).size, glm::ivec3(16, 16, 8));
    Scene s2 = SceneOf(two, img, 16, 1.0);
    const Image b = RenderScene(s2, two);
    ASSERT_EQ(a.width, b.width);
    ASSERT_EQ(a.rgba.size(), b.rgba.size());
    EXPECT_EQ(0, std::memcmp(a.rgba.data(), b.rgba.data(), a.rgba.size() * sizeof(float)));
    // Level 2 differs from level 0 (its values are offset by 120), so the choice shows.
    ReadOptions zero;
    zero.level = 0;
    DatasetProvider z(zero);
    const Image c = RenderScene(SceneOf(z, img, 16, 1.0), z);
    EXPECT_NE(0, std::memcmp(a.rgba.data(), c.rgba.data(), a.rgba.size() * sizeof(float)));
}

TEST(MultiscaleProvider, OutOfCoreMarchesTheFramesLevelInBricks) {
    TempDir dir;
    const std::string img = WritePyramid(dir);
    const uint64_t budget = 4 << 10;  // level 0 holds 32 KiB, level 1 8 KiB, level 2 2 KiB
    DatasetProvider whole;
    DatasetProvider bricked(ReadOptions{}, budget);
    LazyProvider movie(uint64_t(64) << 20, false, ReadOptions{}, budget);
    movie.Open({img});
    RenderOptions oc;
    oc.memoryBudgetBytes = budget;
    uint64_t reads = 0, movieReads = 0;
    const std::pair<int, int> cases[] = {{64, 0}, {32, 1}, {16, 2}};
    for (const auto &[pixels, level] : cases) {
        const Scene s = SceneOf(whole, img, pixels, 1.0);
        const Image want = RenderScene(s, whole);
        ASSERT_EQ(whole.LevelOf(img), level);
        for (VolumeProvider *p :
             {static_cast<VolumeProvider *>(&bricked), static_cast<VolumeProvider *>(&movie)}) {
            const Image got = RenderScene(s, *p, oc);
            ASSERT_EQ(got.rgba.size(), want.rgba.size());
            EXPECT_EQ(
                0, std::memcmp(got.rgba.data(), want.rgba.data(), want.rgba.size() * sizeof(float)))
                << pixels << " pixels";
        }
        movie.ReleaseFrames();
        // Levels 0 and 1 exceed the budget: bricks; level 2 fits: read whole.
        const uint64_t now = bricked.brickCache->Stats().reads;
        const uint64_t movieNow = movie.brickCache->Stats().reads;
        EXPECT_EQ(now > reads, level < 2) << pixels << " pixels";
        EXPECT_EQ(movieNow > movieReads, level < 2) << pixels << " pixels";
        reads = now, movieReads = movieNow;
    }
}

TEST(MultiscaleProvider, MovieFramesSwitchLevels) {
    TempDir dir;
    const std::string img = WritePyramid(dir);
    LazyProvider p(uint64_t(64) << 20, false);
    p.Open({img});
    EXPECT_EQ(p.Dataset(img).Kind(), std::string("multiscale"));
    // Before any frame: the coarsest level open, the header at level 0.
    EXPECT_EQ(p.LevelOf(img), 2);
    EXPECT_EQ(p.Info(img).size, glm::ivec3(64, 64, 8));
    int last = -1;
    for (double zoom : {1.0, 2.0, 4.0}) {
        const Scene s = SceneOf(p, img, 16, zoom);
        p.BeginFrame(s);
        const Volume &v = p.Get(s.layers[0].channels[0].source, 0);
        const int level = p.LevelOf(img);
        EXPECT_EQ(level, zoom == 1.0 ? 2 : zoom == 2.0 ? 1 : 0);
        // Every level spans level 0's 64 x 64 x 8 um.
        EXPECT_EQ(v.size.x, 64 >> level);
        EXPECT_DOUBLE_EQ(v.size.x * v.spacing.x, 64.0);
        EXPECT_DOUBLE_EQ(v.size.z * v.spacing.z, 8.0);
        EXPECT_NE(level, last);
        last = level;
        p.ReleaseFrames();
    }
}

// A bioformats2raw store of two series: series 0 with three levels, series 1 with two
// and its values offset by 100. One scene shows both as two channels; at 16 pixels
// (4 um per pixel) each reads its own coarsest level, 2 and 1, and its own voxels.
TEST(MultiscaleProvider, SeriesOfOneStoreFollowTheirOwnLevels) {
    TempDir dir;
    const std::string root = dir / "b2r.zarr";
    WritePyramid(root + "/0", 3, 0);
    WritePyramid(root + "/1", 2, 100);
    WriteFile(root + "/.zattrs", std::string("{\"bioformats2raw.layout\": 3}"));
    WriteFile(root + "/.zgroup", std::string("{\"zarr_format\": 2}"));
    Scene scene;
    scene.width = scene.height = 16;
    Group g;
    for (const char *series : {"0", "1"}) {
        Channel c;
        c.source = VolumeRef{root, 0, -1};
        c.source.series = series;
        g.channels.push_back(c);
    }
    scene.layers.push_back(g);
    const VolumeRef ref0 = g.channels[0].source, ref1 = g.channels[1].source;
    const std::string a0 = DatasetAddress(ref0), a1 = DatasetAddress(ref1);
    // Voxel (5, 3, 2) of the level each series is read at.
    auto expect = [](const Volume &v, int level, int offset) {
        EXPECT_EQ(v.size.x, 64 >> level);
        EXPECT_DOUBLE_EQ(v.size.x * v.spacing.x, 64.0);  // level 0's extent
        EXPECT_EQ(v.Value(5, 3, 2), float(PyramidValue({2, 3, 5}, level, offset)));
    };

    DatasetProvider eager;
    EXPECT_EQ(eager.Info(a0).levels.size(), 3u);
    EXPECT_EQ(eager.Info(a1).levels.size(), 2u);
    eager.BeginFrame(scene);
    expect(eager.Get(ref0, 0), 2, 0);
    expect(eager.Get(ref1, 0), 1, 100);
    EXPECT_EQ(eager.LevelOf(a0), 2);
    EXPECT_EQ(eager.LevelOf(a1), 1);

    LazyProvider lazy(uint64_t(64) << 20, false);
    lazy.Open(SceneFiles(scene));
    EXPECT_EQ(lazy.LevelOf(a0), 2);  // the coarsest, before any frame
    EXPECT_EQ(lazy.LevelOf(a1), 1);
    scene.width = scene.height = 64;  // 1 um per pixel: level 0 for both
    lazy.BeginFrame(scene);
    expect(lazy.Get(ref0, 0), 0, 0);
    expect(lazy.Get(ref1, 0), 0, 100);
    EXPECT_EQ(lazy.LevelOf(a0), 0);
    EXPECT_EQ(lazy.LevelOf(a1), 0);
    lazy.ReleaseFrames();
}

}  // namespace
}  // namespace fluoray
