// serve's VolumeCache over a multiresolution file: each render reads the level the
// level-of-detail rule picks for its view (as `fluoray render` does), and a level whose
// voxels exceed the cache's budget is marched brick by brick from the file; either way
// the frame equals the CLI provider's (DatasetProvider) bit for bit.
#include <gtest/gtest.h>

#include "api/dataset_provider.h"
#include "api/default_scene.h"
#include "io/zarr_writer.h"
#include "serve/volume_cache.h"

namespace fluoray::serve {
namespace {

using fluoray::testing::TempDir;

// 64 x 64 x 8 voxels of 1 um at level 0, halved in x and y twice (scales 1, 2, 4); each
// level's values offset by 60, so the level read shows in the image.
std::string WritePyramid(const TempDir &dir) {
    const std::string img = dir / "pyr.zarr";
    const nlohmann::json axes =
        nlohmann::json::array({{{"name", "z"}, {"type", "space"}, {"unit", "micrometer"}},
                               {{"name", "y"}, {"type", "space"}, {"unit", "micrometer"}},
                               {{"name", "x"}, {"type", "space"}, {"unit", "micrometer"}}});
    for (int l = 0; l < 3; ++l) {
        fluoray::testing::ZarrSpec s;
        s.codec = "zlib";
        s.shape = {8, 64 >> l, 64 >> l};
        s.chunks = {4, 16, 16};
        fluoray::testing::WriteZarrArray(
            img + "/" + std::to_string(l), s, [l](const std::vector<int64_t> &i) {
                return uint64_t((i[0] * 20 + i[1] * 3 + i[2] * 2 + 60 * l) % 256);
            });
    }
    fluoray::testing::WriteOmeZarrGroup(img, axes, {"0", "1", "2"},
                                        {{1, 1, 1}, {1, 2, 2}, {1, 4, 4}});
    return img;
}

Scene SceneOf(VolumeProvider &p, const std::string &img, int pixels) {
    Scene scene = DefaultScene({img}, {p.Info(img)});
    scene.width = scene.height = pixels;
    return scene;
}

void ExpectSame(const Image &a, const Image &b, const std::string &what) {
    ASSERT_EQ(a.rgba.size(), b.rgba.size()) << what;
    size_t lit = 0;
    for (size_t i = 0; i < a.rgba.size(); ++i) {
        ASSERT_EQ(a.rgba[i], b.rgba[i]) << what << " component " << i;
        lit += a.rgba[i] > 0.0f;
    }
    EXPECT_GT(lit, 0u) << what;
}

TEST(VolumeCacheLevels, EachFrameReadsTheLevelOfItsView) {
    TempDir dir;
    const std::string img = WritePyramid(dir);
    VolumeCache cache(64 << 20);
    DatasetProvider cli;
    // 64 um fill 16, 32, 64 pixels: 4, 2, 1 um per pixel, levels 2, 1, 0.
    const std::pair<int, int> cases[] = {{16, 2}, {32, 1}, {64, 0}, {16, 2}};
    for (const auto &[pixels, level] : cases) {
        VolumeCache::Pins pins(cache);
        const Scene s = SceneOf(pins, img, pixels);
        const Image got = RenderScene(s, pins, pins.Options());
        EXPECT_EQ(pins.LevelOf(img), level) << pixels;
        const Image want = RenderScene(s, cli);
        ASSERT_EQ(cli.LevelOf(img), level) << pixels;
        ExpectSame(got, want, std::to_string(pixels) + " pixels");
    }
    // Each level read once, the repeated view from the cache.
    EXPECT_EQ(cache.Stats().misses, 3u);
    EXPECT_EQ(cache.Stats().hits, 1u);
}

TEST(VolumeCacheLevels, ALevelOverTheBudgetIsMarchedInBricks) {
    TempDir dir;
    const std::string img = WritePyramid(dir);
    const uint64_t budget = 4 << 10;  // level 0 holds 32 KiB, level 1 8 KiB, level 2 2 KiB
    VolumeCache cache(budget);
    DatasetProvider cli;
    uint64_t reads = 0;
    for (int pixels : {64, 32}) {  // levels 0 and 1 (the latter under level 0's extent)
        VolumeCache::Pins pins(cache);
        const Scene s = SceneOf(pins, img, pixels);
        const Image got = RenderScene(s, pins, pins.Options());
        EXPECT_GT(cache.BrickStats().reads, reads) << pixels << ": not bricked";
        reads = cache.BrickStats().reads;
        ExpectSame(got, RenderScene(s, cli), std::to_string(pixels) + " pixels");
    }
    EXPECT_EQ(cache.Stats().misses, 0u);  // neither level read whole
    VolumeCache::Pins pins(cache);
    const Scene s = SceneOf(pins, img, 16);  // level 2 fits: read whole
    ExpectSame(RenderScene(s, pins, pins.Options()), RenderScene(s, cli), "16 pixels");
    EXPECT_EQ(cache.Stats().misses, 1u);
    EXPECT_EQ(cache.BrickStats().reads, reads);
}

}  // namespace
}  // namespace fluoray::serve
