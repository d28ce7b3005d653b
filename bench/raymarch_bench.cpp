// Ray-marcher benchmarks on the race scene (bench/bench_volume.h): DVR and MIP,
// orthographic and perspective, per engine. Counters: ms per frame, samples per second
// (the samples the reference takes, t0 + (j + ½)Δt over every ray, so engines that skip
// get credit for the work they avoid) and peak resident memory.
//
//   build-fast/raymarch_bench --benchmark_min_time=2
//   FLUORAY_BENCH_SIZE=256x256x64 FLUORAY_BENCH_IMAGE=512 build-fast/raymarch_bench
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include <benchmark/benchmark.h>

#include "bench/bench_volume.h"
#include "core/parallel.h"
#include "raymarch/render.h"

using namespace fluoray;

namespace {

glm::ivec3 gVolumeSize{512, 512, 128};
int gImage = 1024;
std::unique_ptr<Volume> gVolume;

const Volume &BenchVolume() {
    if (!gVolume) gVolume = std::make_unique<Volume>(MakeBenchVolume(gVolumeSize));
    return *gVolume;
}

// The number of samples the reference marcher places on every ray of the frame.
double ReferenceSamples(const MarchContext &ctx) {
    double n = 0.0;
    const Camera &cam = ctx.camera;
    for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
            Ray ray = cam.GenerateRay(x + 0.5, y + 0.5);
            float t0, t1;
            if (!IntersectBox(ray, ctx.worldClip, &t0, &t1)) continue;
            float len = glm::length(ray.d * ctx.invSpacing);
            if (!(len > 0.0f)) continue;
            float dt = ctx.stepIndex / len;
            n += std::max(0.0f, std::ceil((t1 - t0) / dt - 0.5f));
        }
    return n;
}

enum class Engine { Reference };
const char *EngineName(Engine e) {
    switch (e) {
        case Engine::Reference:
            return "reference";
    }
    return "?";
}

void BM_Render(benchmark::State &state, Engine engine, RenderMode mode, Projection projection,
               int threads) {
    const Volume &vol = BenchVolume();
    SetThreadCount(threads);
    TransferFunction tf = BenchTransferFunction(mode);
    MarchSettings ms = BenchMarchSettings(mode);
    Camera cam = BenchCamera(vol, projection, gImage, gImage);
    double samples = ReferenceSamples(CommitMarch(vol, tf, ms, cam));
    (void)engine;
    for (auto _ : state) {
        ChannelImage img = RenderChannel(vol, tf, ms, cam);
        benchmark::DoNotOptimize(img.image.rgba.data());
    }
    double frames = double(state.iterations());
    state.counters["ms_per_frame"] =
        benchmark::Counter(frames * 1e3, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
    state.counters["samples_per_s"] =
        benchmark::Counter(frames * samples, benchmark::Counter::kIsRate);
    state.counters["Msamples_per_frame"] = samples * 1e-6;
    state.counters["peak_rss_MB"] = double(PeakRssBytes()) / (1024.0 * 1024.0);
    state.counters["volume_MB"] = double(vol.bytes.size()) / (1024.0 * 1024.0);
    SetThreadCount(0);
}

}  // namespace

int main(int argc, char **argv) {
    if (const char *s = std::getenv("FLUORAY_BENCH_SIZE"))
        std::sscanf(s, "%dx%dx%d", &gVolumeSize.x, &gVolumeSize.y, &gVolumeSize.z);
    if (const char *s = std::getenv("FLUORAY_BENCH_IMAGE")) gImage = std::atoi(s);
    char vol[64];
    std::snprintf(vol, sizeof vol, "vol:%dx%dx%d_u16/image:%dx%d", gVolumeSize.x, gVolumeSize.y,
                  gVolumeSize.z, gImage, gImage);
    for (Engine engine : {Engine::Reference})
        for (RenderMode mode : {RenderMode::Dvr, RenderMode::Mip})
            for (Projection proj : {Projection::Orthographic, Projection::Perspective})
                for (int threads : {2}) {
                    std::string name = std::string("Render/") + EngineName(engine) + "/" +
                                       RenderModeName(mode) + "/" +
                                       (proj == Projection::Orthographic ? "ortho" : "persp") +
                                       "/" + vol + "/threads:" + std::to_string(threads);
                    benchmark::RegisterBenchmark(name.c_str(), BM_Render, engine, mode, proj,
                                                 threads)
                        ->Unit(benchmark::kMillisecond)
                        ->UseRealTime()
                        ->MinTime(1.0);
                }
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
