// Depth mode with N channels (spec section 6): one march that samples every channel at
// shared positions, against N separate single-channel marches of the reference
// integrator; each with the reference integrator and with the fast path (packets). Its
// cost should grow close to linearly in N: one ray setup and one walk, N samples per step.
// 256×256×64 u16 phantom channels, 512×512 image, 2 threads; the real-time column is the time per
// frame.
#include <benchmark/benchmark.h>

#include "core/parallel.h"
#include "core/phantom.h"
#include "raymarch/depth_group.h"
#include "raymarch/render.h"

using namespace fluoray;

namespace {

const std::vector<Volume> &Channels() {
    static std::vector<Volume> channels = [] {
        std::vector<Volume> out;
        for (uint32_t seed = 1; out.size() < 4; ++seed) {
            PhantomSettings ps;
            ps.size = {256, 256, 64};
            ps.channels = 3;
            ps.seed = seed;
            Dataset ds = MakePhantom(ps);
            for (Volume &v : ds.volumes)
                if (out.size() < 4) out.push_back(std::move(v));
        }
        return out;
    }();
    return channels;
}

Camera BenchCamera() {
    CameraSettings cs;
    cs.angles = {30.0, 20.0, 0.0};
    cs.zoom = 1.4;
    return OrbitCamera(Channels()[0].WorldBounds(), cs, 512, 512);
}

void DepthGroup(benchmark::State &state, bool reference, bool shading = false) {
    const int n = int(state.range(0));
    SetThreadCount(2);
    std::vector<DepthGroupChannel> group;
    for (int c = 0; c < n; ++c) {
        DepthGroupChannel ch;
        ch.volume = &Channels()[c];
        ch.tf.color = glm::vec3(c == 0, c == 1, c >= 2);
        ch.tf.shading = shading;
        ch.settings.reference = reference;
        group.push_back(ch);
    }
    Camera cam = BenchCamera();
    for (auto _ : state) benchmark::DoNotOptimize(RenderDepthGroup(group, cam));
    state.counters["channels"] = n;
}

void SeparateMarches(benchmark::State &state, bool reference) {
    const int n = int(state.range(0));
    SetThreadCount(2);
    Camera cam = BenchCamera();
    MarchSettings ms;
    ms.reference = reference;
    for (auto _ : state)
        for (int c = 0; c < n; ++c)
            benchmark::DoNotOptimize(RenderChannel(Channels()[c], TransferFunction{}, ms, cam));
    state.counters["channels"] = n;
}

}  // namespace

// Rows: the reference integrator, and the fast path (packets: raymarch/packet_march.h).
BENCHMARK_CAPTURE(DepthGroup, reference, true)
    ->Arg(1)
    ->Arg(2)
    ->Arg(4)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(SeparateMarches, reference, true)
    ->Arg(1)
    ->Arg(2)
    ->Arg(4)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(DepthGroup, fast, false)
    ->Arg(1)
    ->Arg(2)
    ->Arg(4)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
// Shaded channels (headlight shading, spec section 2): the gradient's six extra samples.
BENCHMARK_CAPTURE(DepthGroup, shaded_reference, true, true)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(DepthGroup, shaded_fast, false, true)
    ->Arg(1)
    ->Arg(2)
    ->Arg(4)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(SeparateMarches, fast, false)
    ->Arg(1)
    ->Arg(2)
    ->Arg(4)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

BENCHMARK_MAIN();
