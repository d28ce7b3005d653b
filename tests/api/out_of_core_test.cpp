// The out-of-core path of the renderer (RenderOptions::memoryBudgetBytes): a scene whose
// volumes exceed the budget, rendered brick by brick from their files, equals the same
// scene rendered in memory, bit for bit: layered and depth groups, MIP with the shading
// overlay, shadows, meshes, time points of a movie through the brick cache; every stage
// image (render/stage_sink.h) as well.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "api/auto_contrast.h"
#include "api/dataset_provider.h"
#include "api/default_scene.h"
#include "api/lazy_provider.h"
#include "io/test_util.h"
#include "render/brick_cache.h"
#include "render/stage_sink.h"

using namespace fluoray;
using fluoray::test::PageSpec;
using fluoray::test::TempDir;

namespace {

// A 2-channel, 2-time-point ImageJ hyperstack of u16 blobs (uncompressed strips).
std::string WriteHyperstack(const TempDir &dir) {
    const int w = 40, h = 34, nz = 22, nc = 2, nt = 2;
    std::vector<PageSpec> pages;
    for (int t = 0; t < nt; ++t)
        for (int z = 0; z < nz; ++z)
            for (int c = 0; c < nc; ++c) {
                PageSpec p;
                p.width = w, p.height = h, p.bits = 16, p.rowsPerStrip = 5;
                p.data.resize(size_t(w) * h * 2);
                uint16_t *v = reinterpret_cast<uint16_t *>(p.data.data());
                for (int y = 0; y < h; ++y)
                    for (int x = 0; x < w; ++x) {
                        const float dx = x - 14.0f - 10.0f * c - 2.0f * t, dy = y - 17.0f,
                                    dz = z - 11.0f + 3.0f * c;
                        const float r2 = (dx * dx + dy * dy + 4.0f * dz * dz) / 60.0f;
                        v[size_t(y) * w + x] =
                            uint16_t(2500.0f * std::exp(-r2) + float((x * 7 + y * 3 + z) % 40));
                    }
                if (pages.empty())
                    p.description =
                        "ImageJ=1.54f\nimages=88\nchannels=2\nslices=22\nframes=2\n"
                        "hyperstack=true\nspacing=1.5\nunit=micron\n";
                p.xResolution = p.yResolution = 2.0f;
                pages.push_back(p);
            }
    const std::string path = dir.Path("stack.tif");
    fluoray::test::WriteTiff(path, pages);
    return path;
}

std::string WriteObj(const TempDir &dir) {
    const std::string path = dir.Path("plane.obj");
    std::ofstream f(path);
    // A square through the middle of the volume (world units: 0.5 um pixels, 1.5 um z).
    f << "v 2 2 16\nv 18 2 16\nv 18 15 18\nv 2 15 18\nf 1 2 3\nf 1 3 4\n";
    return path;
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

}  // namespace

TEST(OutOfCoreScene, EqualsTheInMemoryRender) {
    TempDir dir;
    const std::string file = WriteHyperstack(dir), mesh = WriteObj(dir);
    const uint64_t budget = 24 << 10;  // one channel's volume is 58 KiB
    DatasetProvider whole;
    DatasetProvider bricked(ReadOptions{}, budget);
    RenderOptions oc;
    oc.memoryBudgetBytes = budget;
    const Scene base = DefaultScene({file}, {bricked.Info(file)});
    struct Case {
        const char *name;
        void (*edit)(Scene *, const std::string &mesh);
    };
    const Case cases[] = {
        {"default", [](Scene *, const std::string &) {}},
        {"depth mode", [](Scene *s, const std::string &) { s->mode = GroupMode::Depth; }},
        {"mip + shading overlay + shadow",
         [](Scene *s, const std::string &) {
             for (Group &g : s->layers)
                 for (Channel &c : g.channels) {
                     c.mode = RenderMode::Mip;
                     c.shadingOverlay = true;
                     c.shadow.enabled = true;
                 }
         }},
        {"perspective, mesh, time point 1",
         [](Scene *s, const std::string &m) {
             s->camera.settings.projection = Projection::Perspective;
             s->camera.settings.angles = {35, 20, 0};
             s->frame = 1;
             MeshLayer l;
             l.file = m;
             s->meshes.push_back(l);
         }},
        {"depth mode with a mesh",
         [](Scene *s, const std::string &m) {
             s->mode = GroupMode::Depth;
             s->camera.settings.angles = {-50, 10, 0};
             MeshLayer l;
             l.file = m;
             s->meshes.push_back(l);
         }},
    };
    for (const Case &c : cases) {
        Scene scene = base;
        scene.width = 48, scene.height = 40;
        c.edit(&scene, mesh);
        const uint64_t readsBefore = bricked.brickCache ? bricked.brickCache->Stats().reads : 0;
        const Image got = RenderScene(scene, bricked, oc);
        ASSERT_TRUE(bricked.brickCache) << c.name;
        EXPECT_GT(bricked.brickCache->Stats().reads, readsBefore) << c.name << ": not bricked";
        EXPECT_LE(bricked.brickCache->Stats().peakBytes, budget);
        ExpectSame(got, RenderScene(scene, whole), c.name);
        if (HasFatalFailure()) return;
    }
}

TEST(OutOfCoreScene, StageImagesEqualTheInMemoryOnes) {
    TempDir dir;
    const std::string file = WriteHyperstack(dir);
    const uint64_t budget = 24 << 10;
    DatasetProvider whole;
    DatasetProvider bricked(ReadOptions{}, budget);
    Scene scene = DefaultScene({file}, {bricked.Info(file)});
    scene.width = 24, scene.height = 20;
    for (Group &g : scene.layers)
        for (Channel &c : g.channels) {
            c.mode = RenderMode::Mip;
            c.shadingOverlay = true;
            c.shadow.enabled = true;
        }
    StageCollector got, want;
    RenderOptions oc, mem;
    oc.memoryBudgetBytes = budget;
    oc.stages = &got;
    mem.stages = &want;
    RenderScene(scene, bricked, oc);
    ASSERT_TRUE(bricked.brickCache && bricked.brickCache->Stats().reads > 0) << "not bricked";
    RenderScene(scene, whole, mem);
    ASSERT_EQ(got.stages.size(), want.stages.size());
    ASSERT_TRUE(want.Find("l0.c0.shading_render") && want.Find("l0.c0.shadow"));
    for (size_t i = 0; i < want.stages.size(); ++i) {
        const StageImage &a = got.stages[i], &b = want.stages[i];
        ASSERT_EQ(a.name, b.name);
        ASSERT_EQ(a.pixels.size(), b.pixels.size()) << a.name;
        for (size_t k = 0; k < a.pixels.size(); ++k)
            ASSERT_TRUE(a.pixels[k] == b.pixels[k] ||
                        (std::isnan(a.pixels[k]) && std::isnan(b.pixels[k])))
                << a.name << " value " << k;
    }
}

TEST(OutOfCoreScene, RawNrrdRendersInBricksEqualToInMemory) {
    TempDir dir;
    // 48 x 40 x 20 u16 blobs (75 KiB), attached raw: a brick source (io/nrrd.h).
    const std::string file = dir.Path("blobs.nrrd");
    {
        std::ofstream f(file, std::ios::binary);
        f << "NRRD0004\ntype: uint16\ndimension: 3\nsizes: 48 40 20\nendian: little\n"
             "encoding: raw\nspacings: 0.5 0.5 1.5\n\n";
        for (int z = 0; z < 20; ++z)
            for (int y = 0; y < 40; ++y)
                for (int x = 0; x < 48; ++x) {
                    const float dx = x - 20.0f, dy = y - 18.0f, dz = 2.0f * (z - 9.0f);
                    const uint16_t v =
                        uint16_t(3000.0f * std::exp(-(dx * dx + dy * dy + dz * dz) / 90.0f) +
                                 float((x * 5 + y * 3 + z) % 50));
                    f.write(reinterpret_cast<const char *>(&v), 2);
                }
    }
    const uint64_t budget = 24 << 10;
    DatasetProvider whole;
    DatasetProvider bricked(ReadOptions{}, budget);
    RenderOptions oc;
    oc.memoryBudgetBytes = budget;
    Scene scene = DefaultScene({file}, {bricked.Info(file)});
    scene.width = 40, scene.height = 36;
    scene.camera.settings.angles = {30, -20, 0};
    const Image got = RenderScene(scene, bricked, oc);
    ASSERT_TRUE(bricked.brickCache);
    EXPECT_GT(bricked.brickCache->Stats().reads, 1u);
    EXPECT_LE(bricked.brickCache->Stats().peakBytes, budget);
    ExpectSame(got, RenderScene(scene, whole), "raw NRRD");
}

TEST(OutOfCoreScene, MovieProviderKeepsBricksAcrossFrames) {
    TempDir dir;
    const std::string file = WriteHyperstack(dir);
    const uint64_t budget = 48 << 10;
    LazyProvider movie(uint64_t(1) << 30, true, ReadOptions{}, budget);
    DatasetProvider whole;
    RenderOptions oc;
    oc.memoryBudgetBytes = budget;
    Scene scene = DefaultScene({file}, {movie.Info(file)});
    scene.width = 32, scene.height = 28;
    movie.Open({file});
    for (int t : {0, 1, 1, 0}) {
        scene.frame = t;
        ExpectSame(RenderScene(scene, movie, oc), RenderScene(scene, whole),
                   "frame " + std::to_string(t));
        movie.ReleaseFrames();
    }
    const BrickCacheStats st = movie.brickCache->Stats();
    EXPECT_GT(st.hits, 0u);  // the repeated time point found bricks still cached
    EXPECT_LE(st.peakBytes, budget);
    EXPECT_EQ(movie.Stats().misses + movie.Stats().readAheadLoads, 0u);  // never read whole
}

TEST(OutOfCoreScene, AutoContrastCountsSlabsWithoutLoading) {
    TempDir dir;
    const std::string file = WriteHyperstack(dir);
    const uint64_t budget = 24 << 10;
    DatasetProvider whole;
    DatasetProvider bricked(ReadOptions{}, budget);
    Scene a = DefaultScene({file}, {bricked.Info(file)}), b = a;
    for (int t : {0, 1}) {
        a.frame = b.frame = t;
        AutoContrast(a, bricked, 2.0, budget);
        AutoContrast(b, whole, 2.0);
        for (size_t g = 0; g < a.layers.size(); ++g)
            for (size_t c = 0; c < a.layers[g].channels.size(); ++c) {
                EXPECT_EQ(a.layers[g].channels[c].tf.low, b.layers[g].channels[c].tf.low);
                EXPECT_EQ(a.layers[g].channels[c].tf.offset, b.layers[g].channels[c].tf.offset);
                EXPECT_GT(a.layers[g].channels[c].tf.low, 0.0f);  // the window moved
            }
    }
}
