#include "raymarch/fast_march.h"

#include <algorithm>
#include <cmath>
#include <mutex>

#include "core/parallel.h"
#include "raymarch/render.h"
#include "raymarch/sampler.h"
#include "raymarch/simd_sample.h"

namespace fluoray {

namespace {

// Per channel and frame: the reference's constants plus the skipping state.
struct FastContext {
    MarchContext march;
    const MacrocellGrid *grid = nullptr;
    std::vector<float> cellVMax;  // ClassifyMacrocells
    // DVR: one bit per cell, set where vMax > −∞ (8 KB for the race volume: it stays in
    // L1 while the gathers stream the volume through; the float array did not).
    std::vector<uint64_t> liveBits;
    bool dvr = false;
    glm::ivec3 lastCell{0};
    VoxelView view;
    bool simd = true;
    bool stats = false;
};

// Per-tile counters (FastMarchStats), merged under a lock after each tile.
struct TileStats {
    uint64_t cellVisits = 0, samplesTaken = 0, runs = 0;
};

// Skipped runs stop this far (in voxels) short of a cell's faces: far more than the
// rounding of p = o + t·d (a few ulps of ~10³), so no skipped sample lies in another cell.
constexpr float kFaceMargin = 1.0f / 64.0f;

// A copy of integrator.cpp's SetupRay, operation for operation: the sample grid must be
// the reference's to the last bit.
struct RaySetup {
    bool hit = false;
    float t0 = 0.0f, dt = 0.0f;
    int samples = 0;
    glm::vec3 oIndex{0.0f}, dIndex{0.0f};
    float depth0 = 0.0f, depthPerT = 0.0f;
    glm::vec3 invD{0.0f};  // 1/dIndex (not in the reference: for cell exits only)
};

RaySetup SetupRay(const Ray &ray, const MarchContext &ctx) {
    RaySetup r;
    float t0, t1;
    if (!IntersectBox(ray, ctx.worldClip, &t0, &t1)) return r;
    r.oIndex = ray.o * ctx.invSpacing - 0.5f;
    r.dIndex = ray.d * ctx.invSpacing;
    float lenIndex = glm::length(r.dIndex);
    if (!(lenIndex > 0.0f)) return r;
    r.dt = ctx.stepIndex / lenIndex;
    r.t0 = t0;
    r.samples = int(std::ceil((t1 - t0) / r.dt - 0.5f));
    r.hit = r.samples > 0;
    r.depth0 = ctx.camera.Depth(ray.o);
    r.depthPerT = float(glm::dot(glm::dvec3(ray.d), ctx.camera.forward));
    r.invD = 1.0f / r.dIndex;
    return r;
}

float Fog(const MarchContext &ctx, float depth) {
    float z = Saturate((depth - ctx.depthNear) / (ctx.depthFar - ctx.depthNear));
    float f = 1.0f - std::exp(-(2.5f * z) * (2.5f * z));
    return f * ctx.settings.fog;
}

inline float SampleT(const RaySetup &r, int j) {
    return r.t0 + (float(j) + 0.5f) * r.dt;
}

// The macrocell that owns sample j, and the last sample jEnd ≥ j of the ray that is
// certainly in the same cell (the run [j, jEnd] may then be skipped as a whole).
size_t CellAt(const FastContext &fc, const RaySetup &r, int j, int *jEnd, TileStats *st) {
    if (st) ++st->cellVisits;
    const int B = kMacrocellSize;
    const glm::ivec3 n = fc.grid->volumeSize;
    glm::vec3 p = r.oIndex + SampleT(r, j) * r.dIndex;
    int c[3];
    float tExit = kInfinity;
    bool nearEntry = false;
    for (int a = 0; a < 3; ++a) {
        // The base voxel as ClampAxis finds it.
        float q = Clamp(p[a], 0.0f, float(n[a] - 1));
        int i = int(q);
        if (i >= n[a] - 1) i = n[a] > 1 ? n[a] - 2 : 0;
        c[a] = int(unsigned(i) / unsigned(B));
        float d = r.dIndex[a], faceLo = float(c[a] * B), faceHi = float((c[a] + 1) * B);
        if (d > 0.0f) {
            if (c[a] < fc.lastCell[a])
                tExit = std::min(tExit, (faceHi - kFaceMargin - r.oIndex[a]) * r.invD[a]);
            nearEntry |= c[a] > 0 && p[a] - faceLo < kFaceMargin;
        } else if (d < 0.0f) {
            if (c[a] > 0) tExit = std::min(tExit, (faceLo + kFaceMargin - r.oIndex[a]) * r.invD[a]);
            nearEntry |= c[a] < fc.lastCell[a] && faceHi - p[a] < kFaceMargin;
        }
    }
    // Sample k is before the exit while t0 + (k + ½)·Δt < tExit. Just past an entry face,
    // rounding may put the next samples back in the cell behind: skip only this one.
    float last = std::ceil((tExit - r.t0) / r.dt - 0.5f) - 1.0f;
    *jEnd = nearEntry ? j : int(std::clamp(last, float(j), float(r.samples - 1)));
    return fc.grid->Index(c[0], c[1], c[2]);
}

inline glm::vec2 ScaledRange(const TransferFunctionConstants &tf, glm::vec2 xRange) {
    float a = tf.invert ? 1.0f - tf.s * xRange.x : tf.s * xRange.x;
    float b = tf.invert ? 1.0f - tf.s * xRange.y : tf.s * xRange.y;
    return glm::vec2(std::min(a, b), std::max(a, b));
}

// Walks the ray's samples in runs: skippable cells (vMax ≤ skipBelow()) are jumped over,
// consecutive other cells form a run of at most kMaxSampleRun samples whose x values the
// kernel computes; consume(j0, count, x, xRange) composites them and returns false to
// stop the ray.
// True when every sample the cell owns has v ≤ skipBelow (DVR: none passes step 2).
inline bool Skippable(const FastContext &fc, size_t cell, float skipBelow) {
    if (fc.dvr) return !((fc.liveBits[cell >> 6] >> (cell & 63)) & 1u);
    return fc.cellVMax[cell] <= skipBelow;
}

template <typename SkipBelow, typename Consume>
void MarchRuns(const FastContext &fc, const RaySetup &r, TileStats *st, SkipBelow &&skipBelow,
               Consume &&consume) {
    float x[kMaxSampleRun];
    int j = 0;
    while (j < r.samples) {
        int jEnd;
        size_t cell = CellAt(fc, r, j, &jEnd, st);
        if (Skippable(fc, cell, skipBelow())) {
            j = jEnd + 1;
            continue;
        }
        // Extend the run over the following cells that must be sampled too.
        int k = jEnd + 1;
        while (k < r.samples && k - j < kMaxSampleRun) {
            int kEnd;
            size_t next = CellAt(fc, r, k, &kEnd, st);
            if (Skippable(fc, next, skipBelow())) break;
            k = kEnd + 1;
        }
        k = std::min({k, r.samples, j + kMaxSampleRun});
        SampleRun run{r.oIndex, r.dIndex, r.t0, r.dt, j, k - j};
        if (st) ++st->runs, st->samplesTaken += uint64_t(k - j);
        glm::vec2 range =
            fc.simd ? SampleRunSimd(fc.view, run, x) : SampleRunScalar(fc.view, run, x);
        if (!consume(j, k - j, x, range)) return;
        j = k;
    }
}

template <typename T>
PixelResult FastDvr(const Ray &ray, const FastContext &fc, const RaySetup &r, TileStats *st) {
    const MarchContext &ctx = fc.march;
    const VoxelGrid<T> grid(*ctx.volume);
    const TransferFunctionConstants &tf = ctx.tf;
    const Interpolation interp = ctx.settings.interpolation;
    PixelResult out;
    glm::vec4 acc(0.0f);
    bool depthSet = false;
    auto consume = [&](int j0, int count, const float *xs, glm::vec2 xRange) {
        glm::vec2 v = ScaledRange(tf, xRange);
        if (AllRejected(tf, v.x, v.y)) return true;
        for (int k = 0; k < count; ++k) {
            // From here on, the reference's loop body (integrator.cpp, IntegrateDvr).
            const float x = xs[k];
            float v0 = tf.invert ? 1.0f - tf.s * x : tf.s * x;
            if (AllRejected(tf, v0, v0)) continue;  // solid mode is left to the reference
            int j = j0 + k;
            float t = SampleT(r, j);
            glm::vec3 p = r.oIndex + t * r.dIndex;
            glm::vec3 delta(0.0f);
            float g = 0.0f;
            if (ctx.needGradient) {
                delta = CentralDifference(grid, p, interp);
                g = ctx.gradientScale * glm::length(delta);
            }
            float vv, tt;
            if (!EvaluateIntensity(tf, x, g, &vv, &tt)) continue;
            glm::vec4 c = SampleColor(tf, tt);
            if (ctx.shading) {
                glm::vec3 nrm = delta * ctx.spacing;
                float len = glm::length(nrm);
                if (len > 0.0f) {
                    float lambda = std::fabs(glm::dot(ray.d, nrm / len));
                    float s = HeadlightShading(lambda, ctx.shadingAmbient, ctx.shadingSpecular);
                    c.r *= s, c.g *= s, c.b *= s;
                }
            }
            if (ctx.settings.fog > 0.0f) {
                float f = Fog(ctx, r.depth0 + t * r.depthPerT);
                c.r *= 1.0f - f, c.g *= 1.0f - f, c.b *= 1.0f - f;
            }
            if (ctx.settings.surfaceDepth && out.surfaceDepth == kInfinity &&
                tt * tt * tf.alpha >= 0.05f)
                out.surfaceDepth = r.depth0 + t * r.depthPerT;
            float transmit = 1.0f - acc.a;
            acc.r += transmit * c.r;
            acc.g += transmit * c.g;
            acc.b += transmit * c.b;
            acc.a += transmit * c.a;
            if (!depthSet && acc.a > 0.5f) {
                out.depth = r.depth0 + t * r.depthPerT;
                depthSet = true;
            }
            if (acc.a >= ctx.settings.earlyTermination) return false;
        }
        return true;
    };
    // DVR skips only cells where every sample is rejected (vMax = −∞).
    auto noThreshold = [] { return -kInfinity; };
    MarchRuns(fc, r, st, noThreshold, consume);
    out.rgba = acc;
    return out;
}

template <typename T>
PixelResult FastMip(const FastContext &fc, const RaySetup &r, TileStats *st) {
    const MarchContext &ctx = fc.march;
    const VoxelGrid<T> grid(*ctx.volume);
    const TransferFunctionConstants &tf = ctx.tf;
    const Interpolation interp = ctx.settings.interpolation;
    const bool cmip = ctx.settings.mode == RenderMode::Cmip;
    PixelResult out;
    glm::vec4 mx(0.0f);
    float best = 0.0f, bestV = 0.0f, bestT = 0.0f;
    glm::vec3 bestP(0.0f);
    // t = clamp(v/m, ε, u)^e is monotone in v, and the sample colour is monotone in t:
    // a sample whose v is at most the current maximum's v can change neither the maximum
    // (ties keep the first) nor the per-component maximum colour. Before any maximum,
    // v ≤ 0 gives t = 0 when ε = 0 (nothing either). While a surface depth is still
    // wanted, every sample is looked at.
    float vBest = tf.tMin > 0.0f ? -kInfinity : 0.0f;
    auto skipBelow = [&] {
        return ctx.settings.surfaceDepth && out.surfaceDepth == kInfinity ? -kInfinity : vBest;
    };
    auto consume = [&](int j0, int count, const float *xs, glm::vec2 xRange) {
        glm::vec2 v = ScaledRange(tf, xRange);
        float below = skipBelow();
        if (v.y <= below || AllRejected(tf, v.x, v.y)) return true;
        for (int k = 0; k < count; ++k) {
            const float x = xs[k];
            float v0 = tf.invert ? 1.0f - tf.s * x : tf.s * x;
            if (v0 <= below) continue;
            // From here on, the reference's loop body (integrator.cpp, IntegrateMip).
            int j = j0 + k;
            float vv, tt;
            if (!EvaluateIntensity(tf, x, 0.0f, &vv, &tt)) continue;
            float t = SampleT(r, j);
            glm::vec4 c = SampleColor(tf, tt);
            mx = glm::max(mx, c);
            if (ctx.settings.surfaceDepth && out.surfaceDepth == kInfinity &&
                tt * tt * tf.alpha >= 0.05f) {
                out.surfaceDepth = r.depth0 + t * r.depthPerT;
                below = skipBelow();
            }
            if (tt > best) {
                best = tt, bestV = vv, bestT = t, bestP = r.oIndex + t * r.dIndex;
                vBest = v0;
                below = skipBelow();
            }
        }
        return true;
    };
    MarchRuns(fc, r, st, skipBelow, consume);
    out.rgba = mx;
    if (best > 0.0f) {
        out.maxValue = best;
        out.depth = r.depth0 + bestT * r.depthPerT;
        if (cmip) {
            const MarchSettings &s = ctx.settings;
            float a = 0.0f;
            switch (s.colormapSource) {
                case ColormapSource::Intensity:
                    a = bestV;
                    break;
                case ColormapSource::X:
                    a = 1.0f - (bestP.x + 0.5f) / ctx.gridSize.x;
                    break;
                case ColormapSource::Y:
                    a = 1.0f - (bestP.y + 0.5f) / ctx.gridSize.y;
                    break;
                case ColormapSource::Z:
                    a = 1.0f - (bestP.z + 0.5f) / ctx.gridSize.z;
                    break;
                case ColormapSource::Gradient:
                    a = ctx.gradientScale * glm::length(CentralDifference(grid, bestP, interp));
                    break;
            }
            float range = s.colormapHigh - s.colormapLow;
            out.attribute = Saturate(range != 0.0f ? (a - s.colormapLow) / range : 0.0f);
        }
    }
    return out;
}

template <typename T>
PixelResult IntegrateFast(const Ray &ray, const FastContext &fc, TileStats *st) {
    RaySetup r = SetupRay(ray, fc.march);
    if (!r.hit) return PixelResult{};
    if (fc.march.settings.mode == RenderMode::Dvr) return FastDvr<T>(ray, fc, r, st);
    return FastMip<T>(fc, r, st);
}

template <typename T>
void RenderTileFast(const FastContext &fc, ROI tile, ChannelImage *out, TileStats *st) {
    Image &img = out->image;
    const bool mipData = out->HasMipData();
    const bool surface = !out->surfaceDepth.empty();
    for (int y = tile.y0; y < tile.y1; ++y)
        for (int x = tile.x0; x < tile.x1; ++x) {
            Ray ray = fc.march.camera.GenerateRay(x + 0.5, y + 0.5);
            PixelResult px = IntegrateFast<T>(ray, fc, st);
            size_t i = img.Index(x, y);
            img.SetPixel(x, y, px.rgba);
            img.depth[i] = px.depth;
            if (mipData) {
                out->maxValue[i] = px.maxValue;
                out->attribute[i] = px.attribute;
            }
            if (surface) out->surfaceDepth[i] = px.surfaceDepth;
        }
}

}  // namespace

bool FastMarchSupports(const Volume &volume, const TransferFunction &tf,
                       const MarchSettings &settings) {
    if (volume.VoxelCount() == 0) return false;
    if (settings.mode == RenderMode::Dvr && !tf.alphaEnabled) return false;
    return true;
}

ChannelImage RenderChannelFast(const Volume &volume, const TransferFunction &tf,
                               const MarchSettings &settings, const Camera &camera,
                               const FastMarchOptions &options) {
    if (!FastMarchSupports(volume, tf, settings)) {
        MarchSettings s = settings;
        s.reference = true;
        return RenderChannel(volume, tf, s, camera);
    }
    // 1. The reference's per-frame constants, the grid and its classification.
    FastContext fc;
    fc.march = CommitMarch(volume, tf, settings, camera);
    MacrocellGrid ownGrid;
    if (!options.grid || options.grid->volumeSize != volume.size) {
        ownGrid = BuildMacrocellGrid(volume);
        fc.grid = &ownGrid;
    } else {
        fc.grid = options.grid;
    }
    fc.cellVMax = ClassifyMacrocells(*fc.grid, fc.march.tf);
    fc.dvr = settings.mode == RenderMode::Dvr;
    fc.liveBits.assign((fc.cellVMax.size() + 63) / 64, 0);
    for (size_t i = 0; i < fc.cellVMax.size(); ++i)
        if (fc.cellVMax[i] > -kInfinity) fc.liveBits[i >> 6] |= uint64_t(1) << (i & 63);
    fc.lastCell = fc.grid->cells - 1;
    fc.view.data = volume.bytes.data();
    fc.view.type = volume.type;
    fc.view.size = volume.size;
    fc.view.bytes = volume.bytes.size();
    fc.view.normScale = fc.march.tf.normScale;
    fc.view.normBias = fc.march.tf.normBias;
    fc.view.interpolation = settings.interpolation;
    fc.simd = options.simd && SimdSampleSupports(fc.view);

    // 2. The same image layout as RenderChannel's.
    ChannelImage out(camera.width, camera.height, settings.mode != RenderMode::Dvr);
    if (settings.surfaceDepth || settings.mode != RenderMode::Dvr)
        out.surfaceDepth.assign(out.image.PixelCount(), kInfinity);
    out.depthNear = fc.march.depthNear;
    out.depthFar = fc.march.depthFar;
    out.orthographic = camera.projection == Projection::Orthographic;

    // 3. Fixed tiles in parallel; each pixel on its own.
    if (options.stats) *options.stats = FastMarchStats{};
    std::mutex statsMutex;
    auto tiles = [&](auto tag) {
        using T = decltype(tag);
        ParallelForTiles(camera.width, camera.height, kTileSize, [&](ROI tile) {
            if (!options.stats) return RenderTileFast<T>(fc, tile, &out, nullptr);
            TileStats st;
            RenderTileFast<T>(fc, tile, &out, &st);
            std::lock_guard<std::mutex> lock(statsMutex);
            options.stats->cellVisits += st.cellVisits;
            options.stats->samplesTaken += st.samplesTaken;
            options.stats->runs += st.runs;
        });
    };
    switch (volume.type) {
        case VoxelType::U8:
            tiles(uint8_t{});
            break;
        case VoxelType::U16:
            tiles(uint16_t{});
            break;
        case VoxelType::F32:
            tiles(float{});
            break;
    }
    return out;
}

}  // namespace fluoray
