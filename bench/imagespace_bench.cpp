// Benchmarks of the image-space module on RGBA float frames of 1024² and 2048².
// The synthetic frame is what a march of a confocal stack hands over: opaque-ish domes
// (cells) of smooth depth over an empty background (alpha 0, depth +∞), so the shadow
// filter meets both dense edge regions (dome slopes) and empty ones. The *Rendered rows
// use real renders of the bench volume instead (see BM_StackRendered): their rough
// surface depth makes the shadow 3–4× as costly as on the domes.
//   taskset -c 1 build-img2/imagespace_bench --benchmark_min_time=0.5   (one thread)
//   build-img2/imagespace_bench --benchmark_min_time=0.5                (both threads)
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "bench/bench_volume.h"
#include "core/parallel.h"
#include "imagespace/colormap_mip.h"
#include "imagespace/composite.h"
#include "imagespace/shading_overlay.h"
#include "imagespace/shadow.h"
#include "imagespace/tone_map.h"
#include "raymarch/render.h"

namespace fluoray {
namespace {

// Domes of radius 20–80 px (scaled with the frame) at depths 20–80 in [0, 100].
ChannelImage Frame(int size, uint32_t seed) {
    ChannelImage c(size, size, true);
    c.depthNear = 0.0f;
    c.depthFar = 100.0f;
    c.orthographic = true;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> uni(0.0f, 1.0f);
    const float scale = float(size) / 1024.0f;
    for (int k = 0; k < 60; ++k) {
        const float cx = size * uni(rng), cy = size * uni(rng);
        const float r = scale * (20.0f + 60.0f * uni(rng)), zc = 20.0f + 60.0f * uni(rng);
        const float u = uni(rng), bright = 0.3f + 0.7f * uni(rng);
        const int x0 = std::max(0, int(cx - r)), x1 = std::min(size, int(cx + r) + 1);
        const int y0 = std::max(0, int(cy - r)), y1 = std::min(size, int(cy + r) + 1);
        for (int y = y0; y < y1; ++y)
            for (int x = x0; x < x1; ++x) {
                const float d2 = ((x - cx) * (x - cx) + (y - cy) * (y - cy)) / (r * r);
                if (d2 >= 1.0f) continue;
                const size_t p = size_t(x) + size_t(size) * y;
                const float h = std::sqrt(1.0f - d2);
                const float z = zc - 10.0f * h;
                if (z >= c.image.depth[p]) continue;
                const float a = 0.3f + 0.7f * h;
                c.image.depth[p] = z;
                for (int ch = 0; ch < 3; ++ch) c.image.rgba[p * 4 + ch] = bright * a * a;
                c.image.rgba[p * 4 + 3] = a;
                c.maxValue[p] = bright * h;
                c.attribute[p] = u;
            }
    }
    c.surfaceDepth = c.image.depth;
    return c;
}

const ChannelImage &CachedFrame(int size) {
    static ChannelImage f1024 = Frame(1024, 1), f2048 = Frame(2048, 1);
    static ChannelImage f256 = Frame(256, 1);
    return size == 1024 ? f1024 : (size == 2048 ? f2048 : f256);
}

void BM_ToneMapEqualize(benchmark::State &state) {
    const Image &img = CachedFrame(int(state.range(0))).image;
    ToneParams params(1.0f, 1.135f, 0.5f);
    Image out;
    ToneMapWorkspace ws;
    // Warm-up: first-touch page faults of the outputs (~6 us per 4 KiB page on the
    // development VM) are not part of the operation.
    ToneMap(out, img, params, {}, &ws);
    for (auto _ : state) {
        ToneMap(out, img, params, {}, &ws);
        benchmark::DoNotOptimize(out.rgba.data());
    }
}
BENCHMARK(BM_ToneMapEqualize)
    ->Arg(1024)
    ->Arg(2048)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

void BM_ToneMapEqualizeGamma(benchmark::State &state) {
    const Image &img = CachedFrame(int(state.range(0))).image;
    ToneParams params(1.0f / 1.4f, 1.135f, 0.5f);
    Image out;
    ToneMapWorkspace ws;
    // Warm-up: first-touch page faults of the outputs (~6 us per 4 KiB page on the
    // development VM) are not part of the operation.
    ToneMap(out, img, params, {}, &ws);
    for (auto _ : state) {
        ToneMap(out, img, params, {}, &ws);
        benchmark::DoNotOptimize(out.rgba.data());
    }
}
BENCHMARK(BM_ToneMapEqualizeGamma)
    ->Arg(1024)
    ->Arg(2048)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

void BM_ToneMapReference(benchmark::State &state) {
    const Image &img = CachedFrame(int(state.range(0))).image;
    ToneParams params(1.0f, 1.135f, 0.5f);
    Image out;
    // Warm-up: first-touch page faults of the outputs (~6 us per 4 KiB page on the
    // development VM) are not part of the operation.
    ToneMapReference(out, img, params);
    for (auto _ : state) {
        ToneMapReference(out, img, params);
        benchmark::DoNotOptimize(out.rgba.data());
    }
}
BENCHMARK(BM_ToneMapReference)
    ->Arg(1024)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

void BM_Shadow(benchmark::State &state) {
    const ChannelImage &c = CachedFrame(int(state.range(0)));
    std::vector<float> shade;
    ShadowWorkspace ws;
    // Warm-up: first-touch page faults of the outputs (~6 us per 4 KiB page on the
    // development VM) are not part of the operation.
    Shadow(shade, c, ShadowParams(), &ws);
    for (auto _ : state) {
        Shadow(shade, c, ShadowParams(), &ws);
        benchmark::DoNotOptimize(shade.data());
    }
}
BENCHMARK(BM_Shadow)->Arg(256)->Arg(1024)->Arg(2048)->MeasureProcessCPUTime()->UseRealTime()->Unit(
    benchmark::kMillisecond);

// The dome frame with the window depth over FluoRender's depth range (ShadowParams::
// depthRange = 101·radius; taking the frame as 100 world units across, like its depth
// range, radius = half the diagonal ≈ 70.7): only steep edges are sources.
void BM_ShadowFluoRenderRange(benchmark::State &state) {
    const ChannelImage &c = CachedFrame(int(state.range(0)));
    std::vector<float> shade;
    ShadowWorkspace ws;
    ShadowParams params;
    params.depthRange = 101.0f * 70.7f;
    Shadow(shade, c, params, &ws);  // warm-up
    for (auto _ : state) {
        Shadow(shade, c, params, &ws);
        benchmark::DoNotOptimize(shade.data());
    }
}
BENCHMARK(BM_ShadowFluoRenderRange)
    ->Arg(1024)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// Flat plates instead of domes: q > 0 only along the plates' rims (the sparse case).
void BM_ShadowPlates(benchmark::State &state) {
    const int size = int(state.range(0));
    ChannelImage c = Frame(size, 1);
    for (float &z : c.image.depth)
        if (z < kInfinity) z = std::floor(z / 10.0f) * 10.0f;
    c.surfaceDepth = c.image.depth;
    std::vector<float> shade;
    ShadowWorkspace ws;
    // Warm-up: first-touch page faults of the outputs (~6 us per 4 KiB page on the
    // development VM) are not part of the operation.
    Shadow(shade, c, ShadowParams(), &ws);
    for (auto _ : state) {
        Shadow(shade, c, ShadowParams(), &ws);
        benchmark::DoNotOptimize(shade.data());
    }
}
BENCHMARK(BM_ShadowPlates)
    ->Arg(1024)
    ->Arg(2048)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

void BM_ShadowLiteral(benchmark::State &state) {
    const ChannelImage &c = CachedFrame(int(state.range(0)));
    std::vector<float> shade;
    // Warm-up: first-touch page faults of the outputs (~6 us per 4 KiB page on the
    // development VM) are not part of the operation.
    ShadowLiteral(shade, c, ShadowParams());
    for (auto _ : state) {
        ShadowLiteral(shade, c, ShadowParams());
        benchmark::DoNotOptimize(shade.data());
    }
}
BENCHMARK(BM_ShadowLiteral)
    ->Arg(256)
    ->Iterations(1)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

void BM_ColormapMip(benchmark::State &state) {
    const ChannelImage &c = CachedFrame(int(state.range(0)));
    Image out;
    // Warm-up: first-touch page faults of the outputs (~6 us per 4 KiB page on the
    // development VM) are not part of the operation.
    ColormapMip(out, c, ColormapMipParams());
    for (auto _ : state) {
        ColormapMip(out, c, ColormapMipParams());
        benchmark::DoNotOptimize(out.rgba.data());
    }
}
BENCHMARK(BM_ColormapMip)
    ->Arg(1024)
    ->Arg(2048)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

void BM_Over(benchmark::State &state) {
    const Image &a = CachedFrame(int(state.range(0))).image;
    Image b = a, out;
    // Warm-up: first-touch page faults of the outputs (~6 us per 4 KiB page on the
    // development VM) are not part of the operation.
    Over(out, a, b);
    for (auto _ : state) {
        Over(out, a, b);
        benchmark::DoNotOptimize(out.rgba.data());
    }
}
BENCHMARK(BM_Over)->Arg(1024)->Arg(2048)->MeasureProcessCPUTime()->UseRealTime()->Unit(
    benchmark::kMillisecond);

void BM_Add(benchmark::State &state) {
    const Image &a = CachedFrame(int(state.range(0))).image;
    Image b = a, out;
    // Warm-up: first-touch page faults of the outputs (~6 us per 4 KiB page on the
    // development VM) are not part of the operation.
    Add(out, a, b);
    for (auto _ : state) {
        Add(out, a, b);
        benchmark::DoNotOptimize(out.rgba.data());
    }
}
BENCHMARK(BM_Add)->Arg(1024)->Arg(2048)->MeasureProcessCPUTime()->UseRealTime()->Unit(
    benchmark::kMillisecond);

// The whole 2D stack of one frame with two channels: channel 1 a colour-mapped MIP with
// the shading overlay, channel 2 DVR with the shadow overlay; each tone-mapped with
// equalization; composited (add, the default composite mode); the view pass.
// Second argument: 1 with the shadow filter, 0 without (the shadow dominates).
void BM_Stack(benchmark::State &state) {
    const int size = int(state.range(0));
    const ChannelImage &mipChannel = CachedFrame(size);
    static ChannelImage dvr = Frame(1024, 2);
    const ChannelImage &dvrChannel = size == 1024 ? dvr : mipChannel;
    const Image &shadedWhite = dvrChannel.image;
    ToneParams tone(1.0f, 1.0f, 0.4f), view(1.0f, 1.135f, 0.0f);
    Image mip, a, b, sum, out;
    std::vector<float> shade;
    ShadowWorkspace ws;
    ToneMapWorkspace tws;
    // Warm-up: first-touch page faults of the outputs (~6 us per 4 KiB page on the
    // development VM) are not part of the operation.
    ColormapMip(mip, mipChannel, ColormapMipParams());
    ShadingOverlay(mip, mip, shadedWhite);
    ToneMap(a, mip, tone, {}, &tws);
    const bool withShadow = state.range(1) != 0;
    shade.assign(dvrChannel.image.PixelCount(), 1.0f);
    if (withShadow) Shadow(shade, dvrChannel, ShadowParams(), &ws);
    ApplyShade(b, dvrChannel.image, shade);
    ToneMap(b, b, tone, {}, &tws);
    Add(sum, a, b);
    ViewPass(out, sum, view, glm::vec3(0.0f));
    for (auto _ : state) {
        ColormapMip(mip, mipChannel, ColormapMipParams());
        ShadingOverlay(mip, mip, shadedWhite);
        ToneMap(a, mip, tone, {}, &tws);
        if (withShadow) Shadow(shade, dvrChannel, ShadowParams(), &ws);
        ApplyShade(b, dvrChannel.image, shade);
        ToneMap(b, b, tone, {}, &tws);
        Add(sum, a, b);
        ViewPass(out, sum, view, glm::vec3(0.0f));
        benchmark::DoNotOptimize(out.rgba.data());
    }
}
BENCHMARK(BM_Stack)->Args({1024, 1})->Args({1024, 0})->MeasureProcessCPUTime()->UseRealTime()->Unit(
    benchmark::kMillisecond);

// The same stack on real renders: the bench volume of bench/bench_volume.h (512×512×128,
// the race's phantom) marched at 1024² with the race's camera, orthographic, as the CLI
// renders a scene: a colour-mapped MIP channel (intensity source) with the shading
// overlay's white shaded DVR render, and a DVR channel with the surface depth for the
// shadow. Rendered once per process (a few seconds), then only the 2D passes are timed.
// Second argument: 0 no shadow, 1 the shadow over the marcher's clip-box depth range (as
// the CLI runs it), 2 over FluoRender's depth range (101·radius).
struct RenderedFrames {
    ChannelImage cmip, shadedWhite, dvr;
    float radius = 0.0f;
};

const RenderedFrames &Rendered() {
    static const RenderedFrames frames = [] {
        RenderedFrames f;
        const Volume vol = MakeBenchVolume({512, 512, 128});
        const Camera cam = BenchCamera(vol, Projection::Orthographic, 1024, 1024);
        MarchSettings mip = BenchMarchSettings(RenderMode::Cmip);
        f.cmip = RenderChannel(vol, BenchTransferFunction(RenderMode::Mip), mip, cam);
        TransferFunction white = BenchTransferFunction(RenderMode::Dvr);
        white.color = glm::vec3(1.0f);
        white.shading = true;
        f.shadedWhite = RenderChannel(vol, white, BenchMarchSettings(RenderMode::Dvr), cam);
        MarchSettings dvr = BenchMarchSettings(RenderMode::Dvr);
        dvr.surfaceDepth = true;
        f.dvr = RenderChannel(vol, BenchTransferFunction(RenderMode::Dvr), dvr, cam);
        const glm::vec3 size = vol.WorldBounds().Size();
        f.radius = 0.5f * std::sqrt(size.x * size.x + size.y * size.y);
        return f;
    }();
    return frames;
}

void BM_StackRendered(benchmark::State &state) {
    const RenderedFrames &f = Rendered();
    const int shadow = int(state.range(0));
    ToneParams tone(1.0f, 1.0f, 0.4f), view(1.0f, 1.135f, 0.0f);
    ShadowParams sp;
    sp.zoom = 1.4f;
    if (shadow == 2) sp.depthRange = 101.0f * f.radius;
    Image mip, a, b, sum, out;
    std::vector<float> shade(f.dvr.image.PixelCount(), 1.0f);
    ShadowWorkspace ws;
    ToneMapWorkspace tws;
    auto run = [&] {
        ColormapMip(mip, f.cmip, ColormapMipParams());
        ShadingOverlay(mip, mip, f.shadedWhite.image);
        ToneMap(a, mip, tone, {}, &tws);
        if (shadow) Shadow(shade, f.dvr, sp, &ws);
        ApplyShade(b, f.dvr.image, shade);
        ToneMap(b, b, tone, {}, &tws);
        Add(sum, a, b);
        ViewPass(out, sum, view, glm::vec3(0.0f));
    };
    run();  // warm-up (first-touch page faults of the outputs)
    for (auto _ : state) {
        run();
        benchmark::DoNotOptimize(out.rgba.data());
    }
}
BENCHMARK(BM_StackRendered)
    ->Arg(1)
    ->Arg(0)
    ->Arg(2)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

void BM_ShadowRendered(benchmark::State &state) {
    const RenderedFrames &f = Rendered();
    ShadowParams sp;
    sp.zoom = 1.4f;
    if (state.range(0) == 2) sp.depthRange = 101.0f * f.radius;
    std::vector<float> shade;
    ShadowWorkspace ws;
    Shadow(shade, f.dvr, sp, &ws);  // warm-up
    for (auto _ : state) {
        Shadow(shade, f.dvr, sp, &ws);
        benchmark::DoNotOptimize(shade.data());
    }
}
BENCHMARK(BM_ShadowRendered)
    ->Arg(1)
    ->Arg(2)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

void BM_ViewPass(benchmark::State &state) {
    const Image &img = CachedFrame(int(state.range(0))).image;
    ToneParams view(1.0f, 1.135f, 0.0f);
    Image out;
    ViewPass(out, img, view, glm::vec3(0.0f));  // warm-up
    for (auto _ : state) {
        ViewPass(out, img, view, glm::vec3(0.0f));
        benchmark::DoNotOptimize(out.rgba.data());
    }
}
BENCHMARK(BM_ViewPass)
    ->Arg(1024)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace fluoray

BENCHMARK_MAIN();
