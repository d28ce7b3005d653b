// Cost of meshes in a frame (spec section 9): the DVR benchmark frame of
// bench/raymarch_bench.cpp (512×512×128 u16 phantom, 1024×1024, azimuth 30°, elevation
// 20°) with and without a 1-million-triangle mesh (a UV sphere of 500 stacks × 1000
// slices, scaled to an ellipsoid of 200×200×50 voxels about the volume centre), and its
// parts: the BVH build, the Embree tracing of every pixel ray alone, and the raster that
// replaces it for orthographic frames (its per-frame build alone, and build plus every
// tile's hits).
// Rows: the fast marcher (packets) and the reference, each without and with the mesh
// (raymarch/surface_render.h: hits composited into the integral; the BVH is built once,
// outside the timed frames; the raster is part of every frame), and the fast frame with
// the mesh traced instead of rasterized (fast+mesh-traced). cpu_ms_per_frame is the CPU
// time of all threads, less stretched by a busy machine than the wall time. Dvr/mesh-extra
// gives the mesh's extra time as a share of the frame, from the two fast frames rendered
// in pairs (BM_MeshExtra).
//
//   build-bench/mesh_bench --benchmark_min_time=1
//   FLUORAY_BENCH_SIZE=256x256x64 FLUORAY_BENCH_IMAGE=512 build-bench/mesh_bench
//
// Tool mode (the docs picture, docs/meshes.md): an isosurface of a blurred channel,
//   mesh_bench --isosurface IN CHANNEL SIGMA_VOXELS LEVEL_FRACTION OUT.obj
// level = LEVEL_FRACTION × the blurred channel's maximum.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>

#include <sys/resource.h>

#include <benchmark/benchmark.h>

#include "bench/bench_volume.h"
#include "bench/isosurface.h"
#include "core/parallel.h"
#include "io/format.h"
#include "io/mesh_file.h"
#include "io/obj.h"
#include "raymarch/embree_scene.h"
#include "raymarch/fast_march.h"
#include "raymarch/render.h"
#include "raymarch/surface_render.h"

using namespace fluoray;

namespace {

glm::ivec3 gVolumeSize{512, 512, 128};
int gImage = 1024;
std::unique_ptr<Volume> gVolume;
std::unique_ptr<Mesh> gMesh;
std::unique_ptr<EmbreeScene> gScene;

const Volume &BenchVolume() {
    if (!gVolume) gVolume = std::make_unique<Volume>(MakeBenchVolume(gVolumeSize));
    return *gVolume;
}

const Mesh &BenchMesh() {
    if (!gMesh) {
        gMesh = std::make_unique<Mesh>(UnitSphere(501, 1000));  // 1,000,000 triangles
        glm::dvec3 size = glm::dvec3(gVolumeSize);
        gMesh->transform.scale =
            glm::dvec3(size.x * 200.0 / 512.0, size.y * 200.0 / 512.0, size.z * 50.0 / 128.0);
        gMesh->transform.translate = 0.5 * size;
        gMesh->look.alpha = 0.5f;
        gMesh->look.color = {1.0f, 0.4f, 0.2f};
    }
    return *gMesh;
}

const EmbreeScene &BenchScene() {
    if (!gScene) gScene = std::make_unique<EmbreeScene>(std::vector<Mesh>{BenchMesh()});
    return *gScene;
}

// CPU seconds of every thread of this process so far (user + system): a frame's CPU
// cost, which a busy shared machine stretches less than its wall time.
double ProcessCpuSeconds() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    auto s = [](timeval t) { return double(t.tv_sec) + 1e-6 * double(t.tv_usec); };
    return s(u.ru_utime) + s(u.ru_stime);
}

// FastWithMeshTraced: the fast frame with the mesh traced through Embree for every pixel
// ray (no raster: RenderChannelFast with the plain layer), for comparison.
enum class Frame { Reference, Fast, ReferenceWithMesh, FastWithMesh, FastWithMeshTraced };

void BM_Frame(benchmark::State &state, Frame frame, int threads) {
    const Volume &vol = BenchVolume();
    SetThreadCount(threads);
    TransferFunction tf = BenchTransferFunction(RenderMode::Dvr);
    MarchSettings ms = BenchMarchSettings(RenderMode::Dvr);
    ms.reference = frame == Frame::Reference || frame == Frame::ReferenceWithMesh;
    Camera cam = BenchCamera(vol, Projection::Orthographic, gImage, gImage);
    const bool withMesh = frame == Frame::ReferenceWithMesh || frame == Frame::FastWithMesh ||
                          frame == Frame::FastWithMeshTraced;
    const EmbreeScene *meshes = withMesh ? &BenchScene() : nullptr;
    const SurfaceLayer traced{meshes, false};
    FastMarchOptions tracedOptions;
    tracedOptions.surfaces = &traced;
    double seconds = 0.0;
    const double cpu0 = ProcessCpuSeconds();
    for (auto _ : state) {
        auto start = std::chrono::steady_clock::now();
        ChannelImage img = frame == Frame::FastWithMeshTraced
                               ? RenderChannelFast(vol, tf, ms, cam, tracedOptions)
                           : meshes ? RenderChannelWithSurfaces(vol, tf, ms, cam, {meshes, false})
                                    : RenderChannel(vol, tf, ms, cam);
        benchmark::DoNotOptimize(img.image.rgba.data());
        seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    state.counters["ms_per_frame"] = seconds / double(state.iterations()) * 1e3;
    state.counters["cpu_ms_per_frame"] =
        (ProcessCpuSeconds() - cpu0) / double(state.iterations()) * 1e3;
    state.counters["triangles"] = meshes ? double(meshes->TriangleCount()) : 0.0;
    state.counters["peak_rss_MB"] = double(PeakRssBytes()) / (1024.0 * 1024.0);
    SetThreadCount(0);
}

// The mesh's extra time, made robust against a shared machine's drift: each iteration renders
// the fast frame and then the same frame with the mesh, back to back, so both see the
// same load; extra_pct is the median over the pairs of (with mesh / without − 1)·100, by
// wall time, and cpu_extra_pct the same by the CPU time of all threads. fast_ms and
// mesh_ms are the medians of the frames themselves.
//   mesh_bench --benchmark_filter=mesh-extra --benchmark_min_time=10
void BM_MeshExtra(benchmark::State &state, int threads) {
    const Volume &vol = BenchVolume();
    const EmbreeScene &scene = BenchScene();
    SetThreadCount(threads);
    const TransferFunction tf = BenchTransferFunction(RenderMode::Dvr);
    const MarchSettings ms = BenchMarchSettings(RenderMode::Dvr);
    const Camera cam = BenchCamera(vol, Projection::Orthographic, gImage, gImage);
    std::vector<double> fast, mesh, extra, cpuExtra;
    // One frame: its wall and CPU seconds.
    auto frame = [&](bool withMesh) {
        const auto start = std::chrono::steady_clock::now();
        const double cpu0 = ProcessCpuSeconds();
        ChannelImage img = withMesh ? RenderChannelWithSurfaces(vol, tf, ms, cam, {&scene, false})
                                    : RenderChannel(vol, tf, ms, cam);
        benchmark::DoNotOptimize(img.image.rgba.data());
        return std::pair<double, double>(
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
            ProcessCpuSeconds() - cpu0);
    };
    for (auto _ : state) {
        const auto [wallFast, cpuFast] = frame(false);
        const auto [wallMesh, cpuMesh] = frame(true);
        fast.push_back(wallFast), mesh.push_back(wallMesh);
        extra.push_back(wallMesh / wallFast - 1.0);
        cpuExtra.push_back(cpuMesh / cpuFast - 1.0);
    }
    auto median = [](std::vector<double> v) {
        std::sort(v.begin(), v.end());
        const size_t n = v.size();
        return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
    };
    state.counters["fast_ms"] = median(fast) * 1e3;
    state.counters["mesh_ms"] = median(mesh) * 1e3;
    state.counters["extra_pct"] = median(extra) * 100.0;
    state.counters["cpu_extra_pct"] = median(cpuExtra) * 100.0;
    state.counters["pairs"] = double(extra.size());
    SetThreadCount(0);
}

void BM_BuildBvh(benchmark::State &state, int threads) {
    const Mesh &mesh = BenchMesh();
    SetThreadCount(threads);  // Embree uses its own TBB arena; recorded for the row name
    std::vector<Mesh> meshes{mesh};
    for (auto _ : state) {
        EmbreeScene scene(meshes);
        benchmark::DoNotOptimize(&scene);
    }
    SetThreadCount(0);
}

// Every pixel ray's hits, collected and shaded: traced through Embree (raster false), or
// read from the frame's raster of the mesh (raster true; its build is part of the time).
void BM_HitsFrame(benchmark::State &state, bool raster, int threads) {
    const Volume &vol = BenchVolume();
    const EmbreeScene &scene = BenchScene();
    SetThreadCount(threads);
    Camera cam = BenchCamera(vol, Projection::Orthographic, gImage, gImage);
    std::vector<size_t> hitsPerTile(size_t((gImage + kTileSize - 1) / kTileSize) *
                                    ((gImage + kTileSize - 1) / kTileSize));
    const int tilesX = (gImage + kTileSize - 1) / kTileSize;
    const double cpu0 = ProcessCpuSeconds();
    for (auto _ : state) {
        std::unique_ptr<PrimaryRaster> frameRaster = raster ? scene.Rasterize(cam) : nullptr;
        const SurfaceLayer layer{&scene, false, frameRaster.get()};
        ParallelForTiles(gImage, gImage, kTileSize, [&](ROI tile) {
            thread_local std::vector<SurfaceHits> hits;
            TraceTile(layer, cam, tile, &hits);
            size_t n = 0;
            for (int i = 0; i < tile.Width() * tile.Height(); ++i) n += hits[i].hits.size();
            hitsPerTile[size_t(tile.y0 / kTileSize) * tilesX + tile.x0 / kTileSize] = n;
        });
    }
    size_t total = 0;
    for (size_t n : hitsPerTile) total += n;
    state.counters["Mhits_per_frame"] = double(total) * 1e-6;
    state.counters["cpu_ms_per_frame"] =
        (ProcessCpuSeconds() - cpu0) / double(state.iterations()) * 1e3;
    SetThreadCount(0);
}

// The per-frame part of the raster alone: every vertex projected, every triangle binned.
void BM_RasterBuild(benchmark::State &state, int threads) {
    const Volume &vol = BenchVolume();
    const EmbreeScene &scene = BenchScene();
    SetThreadCount(threads);
    Camera cam = BenchCamera(vol, Projection::Orthographic, gImage, gImage);
    for (auto _ : state) {
        std::unique_ptr<PrimaryRaster> raster = scene.Rasterize(cam);
        benchmark::DoNotOptimize(raster.get());
    }
    SetThreadCount(0);
}

int IsosurfaceMain(int argc, char **argv) {
    if (argc != 7) {
        std::fprintf(stderr,
                     "usage: mesh_bench --isosurface IN CHANNEL SIGMA LEVEL_FRACTION OUT.obj\n");
        return 2;
    }
    Dataset ds = ReadDataset(argv[2]);
    const Volume &v = ds.At(std::atoi(argv[3]), 0);
    std::vector<float> f = BlurVolume(v, float(std::atof(argv[4])));
    float mx = 0.0f;
    for (float x : f) mx = std::max(mx, x);
    Mesh m = Isosurface(f, v, float(std::atof(argv[5])) * mx);
    WriteObj(argv[6], m);
    std::printf("wrote %s: %zu triangles, %zu vertices (level %.1f of max %.1f)\n", argv[6],
                m.triangles.size(), m.positions.size(), std::atof(argv[5]) * mx, mx);
    return 0;
}

}  // namespace

int main(int argc, char **argv) {
    if (argc >= 2 && std::strcmp(argv[1], "--isosurface") == 0) {
        try {
            return IsosurfaceMain(argc, argv);
        } catch (const std::exception &e) {
            std::fprintf(stderr, "mesh_bench: %s\n", e.what());
            return 1;
        }
    }
    if (const char *s = std::getenv("FLUORAY_BENCH_SIZE"))
        std::sscanf(s, "%dx%dx%d", &gVolumeSize.x, &gVolumeSize.y, &gVolumeSize.z);
    if (const char *s = std::getenv("FLUORAY_BENCH_IMAGE")) gImage = std::atoi(s);
    char vol[64];
    std::snprintf(vol, sizeof vol, "vol:%dx%dx%d_u16/image:%dx%d", gVolumeSize.x, gVolumeSize.y,
                  gVolumeSize.z, gImage, gImage);
    const int threads = 2;
    const std::string t = "/threads:" + std::to_string(threads);
    benchmark::RegisterBenchmark(("Mesh/BuildBvh/triangles:1000000" + t).c_str(), BM_BuildBvh,
                                 threads)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark((std::string("Mesh/TraceFrame/") + vol + t).c_str(), BM_HitsFrame,
                                 false, threads)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark((std::string("Mesh/RasterBuild/") + vol + t).c_str(),
                                 BM_RasterBuild, threads)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark((std::string("Mesh/RasterFrame/") + vol + t).c_str(), BM_HitsFrame,
                                 true, threads)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    const std::pair<Frame, const char *> frames[] = {
        {Frame::Fast, "fast"},
        {Frame::Reference, "reference"},
        {Frame::FastWithMesh, "fast+mesh"},
        {Frame::FastWithMeshTraced, "fast+mesh-traced"},
        {Frame::ReferenceWithMesh, "reference+mesh"}};
    for (auto [frame, name] : frames)
        benchmark::RegisterBenchmark((std::string("Dvr/") + name + "/" + vol + t).c_str(), BM_Frame,
                                     frame, threads)
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
    benchmark::RegisterBenchmark((std::string("Dvr/mesh-extra/") + vol + t).c_str(), BM_MeshExtra,
                                 threads)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
