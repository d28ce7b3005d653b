#include "raymarch/fast_march.h"

#include <algorithm>
#include <cmath>
#include <mutex>

#include "core/parallel.h"
#include "raymarch/grid_cache.h"
#include "raymarch/mip_attribute.h"
#include "raymarch/packet_march.h"
#include "raymarch/ray_setup.h"
#include "raymarch/render.h"
#include "raymarch/sampler.h"
#include "raymarch/simd_sample.h"
#include "raymarch/surface_render.h"

namespace fluoray {

namespace {

// Per channel and frame: the reference's constants plus the skipping state.
struct FastContext {
    MarchContext march;
    const MacrocellGrid *grid = nullptr;
    bool dvr = false;
    // DVR: EmptyDistance (0 = live; k > 0: the cube of radius k − 1 around is empty).
    std::vector<uint8_t> emptyDistance;
    std::vector<uint8_t> subEmptyDistance;  // the packets' (SubcellEmptyDistance)
    // MIP modes: MipCellBound, and its maximum over the grid.
    std::vector<float> tBound;
    float tBoundMax = kInfinity;
    VoxelView view;
    bool simd = true;
};

// Per-tile counters (FastMarchStats), merged under a lock after each tile.
struct TileStats {
    uint64_t cellVisits = 0, samplesTaken = 0, runs = 0;
};

// Certified-empty stretches stop this far (in voxels) short of a cell's faces: far more
// than the rounding of p = o + t·d (a few ulps of ~10³) and of the face crossings
// t = (face − o)/d, so no skipped sample lies in another cell.
constexpr float kFaceMargin = 1.0f / 64.0f;

// The walk of one ray over the macrocell grid: an incremental 3D DDA (Amanatides–Woo).
// Per axis it keeps the ray's cell and the t of the faces it entered by (tPrev, −∞ for
// the first and last cells, which extend to infinity) and leaves by (tNext, +∞). The
// ray is in the cell's box for t in ∩ₐ [tPrevₐ, tNextₐ]; shrunk by the face margin
// (in t: kFaceMargin/|dₐ| per axis) that interval is certain, whatever the rounding of
// the sample positions, and its samples are the cell's. The walk only ever certifies
// samples as skippable; every sample it does not certify is computed, so a walk that
// strays (a cell picked one off next to a face) costs time, never exactness.
struct CellWalk {
    const RaySetup &r;
    const MacrocellGrid &grid;
    glm::ivec3 cell{0}, step{0}, last{0};
    float tPrev[3], tNext[3], margin[3];
    glm::vec3 invD{0.0f};
    bool ok = true;  // false: a direction so close to a face plane the margins mean nothing

    CellWalk(const RaySetup &ray, const MacrocellGrid &g) : r(ray), grid(g), last(g.cells - 1) {
        for (int a = 0; a < 3; ++a) {
            float d = r.dIndex[a];
            step[a] = d > 0.0f ? 1 : d < 0.0f ? -1 : 0;
            invD[a] = step[a] ? 1.0f / d : 0.0f;
            margin[a] = kFaceMargin * std::fabs(invD[a]);
            if (step[a] && !(std::fabs(invD[a]) < 1e20f)) ok = false;
        }
        Restart(SampleT(r, 0), -1);
    }

    // Face f·B of axis a, crossed at this t (±∞ for the grid's outer faces).
    float FaceT(int a, int f) const { return (float(f * kMacrocellSize) - r.oIndex[a]) * invD[a]; }

    // The per-axis state for cell c on axis a.
    void SetAxis(int a, int c) {
        cell[a] = c;
        if (step[a] > 0) {
            tPrev[a] = c > 0 ? FaceT(a, c) : -kInfinity;
            tNext[a] = c < last[a] ? FaceT(a, c + 1) : kInfinity;
        } else if (step[a] < 0) {
            tPrev[a] = c < last[a] ? FaceT(a, c + 1) : -kInfinity;
            tNext[a] = c > 0 ? FaceT(a, c) : kInfinity;
        } else {
            tPrev[a] = -kInfinity, tNext[a] = kInfinity;
        }
    }

    // The cell of the position at t, per axis (except `keep`), pulled back by the margin
    // against the direction so that a position next to a face starts behind it.
    void Restart(float t, int keep) {
        const glm::ivec3 n = grid.volumeSize;
        for (int a = 0; a < 3; ++a) {
            if (a == keep) continue;
            float p = r.oIndex[a] + t * r.dIndex[a] - float(step[a]) * kFaceMargin;
            float q = Clamp(p, 0.0f, float(n[a] - 1));
            int i = int(q);
            if (i >= n[a] - 1) i = n[a] > 1 ? n[a] - 2 : 0;
            int c = std::min(i / kMacrocellSize, last[a]);
            // After a cube, never step back on the other axes: the walk then always
            // advances (and ends); a cell it should have visited is only not certified.
            if (keep >= 0)
                c = step[a] > 0 ? std::max(c, cell[a]) : step[a] < 0 ? std::min(c, cell[a]) : c;
            SetAxis(a, c);
        }
    }

    size_t Index() const { return grid.Index(cell.x, cell.y, cell.z); }

    // The axis whose face the ray leaves the cell by first.
    int ExitAxis() const {
        int a = tNext[0] < tNext[1] ? 0 : 1;
        return tNext[2] < tNext[a] ? 2 : a;
    }

    // The certain interval of the cube of radius k − 1 cells around the current cell,
    // forward of the ray's entry into the current cell, as samples [*jA, *jB] (empty
    // when *jA > *jB). Also its exit: the axis and t.
    void Certain(int k, int *jA, int *jB, int *exitAxis, float *tExit) const {
        float lo = -kInfinity, hi = kInfinity;
        *exitAxis = -1, *tExit = kInfinity;
        for (int a = 0; a < 3; ++a) {
            lo = std::max(lo, tPrev[a] + margin[a]);
            float tn = tNext[a];
            if (k > 1 && step[a]) {
                int c = cell[a] + step[a] * (k - 1);  // the cube's last cell on this axis
                tn = step[a] > 0 ? (c < last[a] ? FaceT(a, c + 1) : kInfinity)
                                 : (c > 0 ? FaceT(a, c) : kInfinity);
            }
            hi = std::min(hi, tn - margin[a]);
            if (tn < *tExit) *tExit = tn, *exitAxis = a;
        }
        float a = std::ceil((lo - r.t0) / r.dt - 0.5f), b = std::floor((hi - r.t0) / r.dt - 0.5f);
        *jA = int(std::clamp(a, -1.0f, float(r.samples)));
        *jB = int(std::clamp(b, -1.0f, float(r.samples)));
    }

    // Moves to the cell after the cube of radius k − 1 (k = 1: the next cell).
    void Leave(int k, int axis, float t) {
        if (k == 1) {
            SetAxis(axis, cell[axis] + step[axis]);
            return;
        }
        SetAxis(axis, cell[axis] + step[axis] * k);
        Restart(t, axis);
    }
};

// Runs the kernel over samples [j0, j1) in runs of at most kMaxSampleRun and hands each
// run to consume(j0, count, x, xRange); false from consume stops the ray.
template <typename Consume>
bool SampleSpan(const FastContext &fc, const RaySetup &r, int j0, int j1, TileStats *st,
                Consume &&consume) {
    float x[kMaxSampleRun];
    while (j0 < j1) {
        int count = std::min(j1 - j0, kMaxSampleRun);
        SampleRun run{r.oIndex, r.dIndex, r.t0, r.dt, j0, count};
        if (st) ++st->runs, st->samplesTaken += uint64_t(count);
        glm::vec2 range =
            fc.simd ? SampleRunSimd(fc.view, run, x) : SampleRunScalar(fc.view, run, x);
        if (!consume(j0, count, x, range)) return false;
        j0 += count;
    }
    return true;
}

// Walks the ray's cells in order; samples that dead(cellIndex, jNext) certifies are skipped,
// every other sample goes through consume, in order, in runs. `dead` is asked at each
// cell (MIP: against the ray's current maximum), `radius(cellIndex)` gives the k of a
// dead cell's empty cube (1: just the cell). stop() is checked at each cell.
template <typename Dead, typename Radius, typename Stop, typename Consume>
void MarchWalk(const FastContext &fc, const RaySetup &r, TileStats *st, Dead &&dead,
               Radius &&radius, Stop &&stop, Consume &&consume) {
    CellWalk w(r, *fc.grid);
    if (!w.ok) {
        SampleSpan(fc, r, 0, r.samples, st, consume);
        return;
    }
    const float tLast = SampleT(r, r.samples - 1);
    int jNext = 0;  // samples before jNext are done (computed or certified)
    // Live cells cost only the step: the certain interval is needed once a live stretch
    // may hold a full run (its exit is past the t of sample jNext + kMaxSampleRun).
    float tFlush = SampleT(r, kMaxSampleRun);
    while (jNext < r.samples) {
        if (st) ++st->cellVisits;
        size_t cell = w.Index();
        int jA, jB, axis;
        float tExit;
        int k = 1;
        if (dead(cell, jNext)) {
            k = radius(cell);
            w.Certain(k, &jA, &jB, &axis, &tExit);
            if (jA <= jB) {
                if (jA > jNext) {
                    if (!SampleSpan(fc, r, jNext, jA, st, consume)) return;
                    jNext = jA;
                }
                jNext = std::max(jNext, jB + 1);
                tFlush = SampleT(r, jNext + kMaxSampleRun);
            }
        } else {
            axis = w.ExitAxis();
            tExit = w.tNext[axis];
            if (tExit > tFlush) {
                // A long live stretch: compute what is certainly behind, so the ray's
                // state (early termination, the MIP maximum) is current for the cells ahead.
                w.Certain(1, &jA, &jB, &axis, &tExit);
                int j1 = std::min(jB + 1, r.samples);
                if (j1 - jNext >= kMaxSampleRun) {
                    if (!SampleSpan(fc, r, jNext, j1, st, consume)) return;
                    jNext = j1;
                    tFlush = SampleT(r, jNext + kMaxSampleRun);
                }
            }
        }
        if (stop(jNext)) return;
        if (!(tExit <= tLast) || axis < 0) break;
        w.Leave(k, axis, tExit);
    }
    SampleSpan(fc, r, jNext, r.samples, st, consume);
}

inline glm::vec2 ScaledRange(const TransferFunctionConstants &tf, glm::vec2 xRange) {
    float a = tf.invert ? 1.0f - tf.s * xRange.x : tf.s * xRange.x;
    float b = tf.invert ? 1.0f - tf.s * xRange.y : tf.s * xRange.y;
    return glm::vec2(std::min(a, b), std::max(a, b));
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
                delta = CentralDifference(grid, p, interp, ctx.gradientStepZ);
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
                tt * tt * tf.alpha >= kSurfaceAlpha)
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
    // DVR skips only cells where every sample is rejected (vMax = −∞), a whole empty
    // cube at a time.
    auto dead = [&](size_t cell, int) { return fc.emptyDistance[cell] != 0; };
    auto radius = [&](size_t cell) { return int(fc.emptyDistance[cell]); };
    auto never = [](int) { return false; };
    MarchWalk(fc, r, st, dead, radius, never, consume);
    out.rgba = acc;
    return out;
}

template <typename T>
PixelResult FastMip(const FastContext &fc, const RaySetup &r, TileStats *st) {
    const MarchContext &ctx = fc.march;
    const VoxelGrid<T> grid(*ctx.volume);
    const TransferFunctionConstants &tf = ctx.tf;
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
    const bool wantSurface = ctx.settings.surfaceDepth;
    auto pending = [&] { return wantSurface && out.surfaceDepth == kInfinity; };
    auto look = [&](int j0, int count, const float *xs, glm::vec2 xRange) {
        glm::vec2 v = ScaledRange(tf, xRange);
        float below = pending() ? -kInfinity : MipSkipBelow(vBest);
        if (v.y <= below || AllRejected(tf, v.x, v.y)) return true;
        for (int k = 0; k < count; ++k) {
            const float x = xs[k];
            float v0 = tf.invert ? 1.0f - tf.s * x : tf.s * x;
            if (v0 <= below) continue;
            // From here on, the reference's loop body (integrator.cpp, IntegrateMip).
            const int j = j0 + k;
            float vv, tt;
            if (!EvaluateIntensity(tf, x, 0.0f, &vv, &tt)) continue;
            float t = SampleT(r, j);
            glm::vec4 c = SampleColor(tf, tt);
            mx = glm::max(mx, c);
            if (pending() && tt * tt * tf.alpha >= kSurfaceAlpha) {
                out.surfaceDepth = r.depth0 + t * r.depthPerT;
                below = MipSkipBelow(vBest);
            }
            if (tt > best) {
                best = tt, bestV = vv, bestT = t, bestP = r.oIndex + t * r.dIndex;
                vBest = v0;
                below = pending() ? -kInfinity : MipSkipBelow(vBest);
            }
        }
        return true;
    };
    // The ordered walk: once the surface depth (if wanted) is found, a cell is skipped
    // when its bound on t is at most the maximum (ties keep the first sample), and the
    // ray ends once the maximum reaches the bound of the whole volume.
    auto dead = [&](size_t cell, int) { return !pending() && fc.tBound[cell] <= best; };
    auto radius = [](size_t) { return 1; };
    auto stop = [&](int) { return !pending() && best > 0.0f && best >= fc.tBoundMax; };
    MarchWalk(fc, r, st, dead, radius, stop, look);
    out.rgba = mx;
    if (best > 0.0f) {
        out.maxValue = best;
        out.depth = r.depth0 + bestT * r.depthPerT;
        if (cmip) out.attribute = MipAttribute(ctx, grid, bestV, bestP);
    }
    return out;
}

template <typename T>
PixelResult IntegrateFast(const Ray &ray, const FastContext &fc, TileStats *st) {
    RaySetup r = SetupRay(ray, fc.march);
    if (!r.hit) return PixelResult{};
    if (fc.dvr) return FastDvr<T>(ray, fc, r, st);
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
    const bool meshes = options.surfaces && options.surfaces->Active();
    if (!FastMarchSupports(volume, tf, settings)) {
        MarchSettings s = settings;
        s.reference = true;
        return meshes ? RenderChannelWithSurfaces(volume, tf, s, camera, *options.surfaces)
                      : RenderChannel(volume, tf, s, camera);
    }
    // 1. The reference's per-frame constants, the grid and its classification.
    FastContext fc;
    fc.march = CommitMarch(volume, tf, settings, camera);
    std::shared_ptr<const MacrocellGrid> cachedGrid;
    if (!options.grid || options.grid->volumeSize != volume.size) {
        cachedGrid = CachedMacrocellGrid(volume, settings.mode == RenderMode::Dvr);
        fc.grid = cachedGrid.get();
    } else {
        fc.grid = options.grid;
    }
    fc.dvr = settings.mode == RenderMode::Dvr;
    {
        const std::vector<float> vMax = ClassifyMacrocells(*fc.grid, fc.march.tf);
        if (fc.dvr) {
            fc.emptyDistance = EmptyDistance(*fc.grid, vMax);
            if (options.packets)
                fc.subEmptyDistance = SubcellEmptyDistance(fc.grid->subcells,
                                                           ClassifySubcells(*fc.grid, fc.march.tf));
        } else {
            fc.tBound = MipCellBound(vMax, fc.march.tf);
            fc.tBoundMax = *std::max_element(fc.tBound.begin(), fc.tBound.end());
        }
    }  // (vMax freed before the frame buffers: peak memory)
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
    const SurfaceLayer *surfaces =
        options.surfaces && options.surfaces->Active() ? options.surfaces : nullptr;
    if (fc.simd && options.packets && PacketMarchSupports(fc.march, fc.view, surfaces)) {
        PacketFrame frame;
        frame.march = &fc.march;
        frame.view = fc.view;
        frame.cells = fc.dvr ? fc.grid->subcells : fc.grid->cells;
        frame.emptyDistance = fc.subEmptyDistance.data();
        frame.tBound = fc.tBound.data();
        frame.tBoundMax = fc.tBoundMax;
        frame.surfaces = surfaces;
        ParallelForTiles(camera.width, camera.height, kTileSize, [&](ROI tile) {
            if (!options.stats) return RenderTilePacket(frame, tile, &out, nullptr);
            PacketStats st;
            RenderTilePacket(frame, tile, &out, &st);
            std::lock_guard<std::mutex> lock(statsMutex);
            options.stats->cellVisits += st.laneSteps;
            options.stats->samplesTaken += st.samplesTaken;
            options.stats->runs += st.steps;
            options.stats->retries += st.retries;
        });
        return out;
    }
    if (meshes) {  // surfaces the packets do not take: the reference composites them
        MarchSettings s = settings;
        s.reference = true;
        return RenderChannelWithSurfaces(volume, tf, s, camera, *options.surfaces);
    }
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
