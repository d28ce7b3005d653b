// Highway kernels of packet_march.h, compiled once per target by foreach_target and
// picked at run time by HWY_DYNAMIC_DISPATCH.
//
// Layout: a tile's rays are queued in scanline order; LaneState holds the N rays in
// flight as planes (one float or int per lane), loaded into vectors by MarchLanes, which
// steps all lanes until enough of them have ended; their pixels are then written and the
// lanes refilled (Refill, scalar: the reference's SetupRay), and the loop goes on.
// One step of one lane is one sample of its ray, or one jump over empty space.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "raymarch/packet_march.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "raymarch/depth_group.h"
#include "raymarch/empty_space.h"
#include "raymarch/grid_cache.h"
#include "raymarch/mip_attribute.h"
#include "raymarch/packet_march.h"
#include "raymarch/ray_setup.h"
#include "raymarch/render.h"
#include "raymarch/sampler.h"
#include "raymarch/simd_pow-inl.h"
#include "raymarch/surface_hits.h"
#include "raymarch/voxel_fetch-inl.h"

HWY_BEFORE_NAMESPACE();
namespace fluoray {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using MF = hn::Mask<DF>;
using MI = hn::Mask<DI>;

constexpr size_t kLanes = hn::MaxLanes(DF());

// Sanitized builds keep one out-of-line copy of a packet's step and compositing per packet
// type instead of inlining them into the two-packet loop: inlined, -O1 with ASan and UBSan
// took about 14 minutes to compile this file. The checked code is the same.
#if defined(__SANITIZE_ADDRESS__)
#define FLUORAY_PACKET_INLINE HWY_NOINLINE
#else
#define FLUORAY_PACKET_INLINE HWY_INLINE
#endif

// Certified jumps stop this far (in voxels) short of the empty cube's exit faces: far
// more than the rounding of p = o + t·d and of the face crossings t = (face − o)/d. (The
// entry side needs no margin: the lane's own sample lies in the cube, and positions
// computed in float move monotonically along the ray.)
constexpr float kFaceMargin = 1.0f / 64.0f;

// The rays in flight, one plane per quantity.
struct LaneState {
    HWY_ALIGN float ox[kLanes], oy[kLanes], oz[kLanes];  // origin, index space
    HWY_ALIGN float wx[kLanes], wy[kLanes], wz[kLanes];  // direction, world space (shading)
    HWY_ALIGN float dx[kLanes], dy[kLanes], dz[kLanes];  // direction, index space
    HWY_ALIGN float ix[kLanes], iy[kLanes], iz[kLanes];  // 1/d (0 where d = 0)
    HWY_ALIGN float t0[kLanes], dt[kLanes];
    HWY_ALIGN float depth0[kLanes], depthPerT[kLanes];
    HWY_ALIGN int32_t j[kLanes], n[kLanes];  // next sample; sample count (j ≥ n: ended)
    HWY_ALIGN int32_t canSkip[kLanes];       // −1, or 0 for a direction too close to a face
    HWY_ALIGN float c0[kLanes], c1[kLanes], c2[kLanes], c3[kLanes];  // DVR: acc; MIP: max
    HWY_ALIGN float depth[kLanes];  // DVR: where alpha passes 0.5 (∞ until then)
    HWY_ALIGN float surface[kLanes];
    HWY_ALIGN float best[kLanes], bestV[kLanes], bestT[kLanes];  // MIP: the brightest sample
    HWY_ALIGN float bx[kLanes], by[kLanes], bz[kLanes];
    // MIP: v of the brightest sample, or below any v that could matter (see MarchLanes).
    HWY_ALIGN float vBest[kLanes];
    // MIP: the ray's guess (TileQueue): cells whose bound is below it are skipped.
    HWY_ALIGN float guess[kLanes];
    // MIP: −1 while the brightest sample's t (best) and colour wait (Packet::defer).
    HWY_ALIGN int32_t deferred[kLanes];
    int pixel[kLanes];  // index in the tile's queue, −1 for an idle lane
    // Mesh surfaces: the ray's hits (hitCount of them), the first not yet composited
    // (index nextHit) and the one after it, each in its planes (LoadHit): t (∞: none),
    // premultiplied colour with the fog applied, and depth. With the second one at hand
    // a lane moves on to it in SIMD; only a lane with more hits reads its list again.
    const SurfaceHits *hits[kLanes];
    HWY_ALIGN int32_t nextHit[kLanes], hitCount[kLanes];
    HWY_ALIGN float tHit[kLanes];
    HWY_ALIGN float hitR[kLanes], hitG[kLanes], hitB[kLanes], hitA[kLanes], hitDepth[kLanes];
    HWY_ALIGN float tHit1[kLanes];
    HWY_ALIGN float hitR1[kLanes], hitG1[kLanes], hitB1[kLanes], hitA1[kLanes], hitDepth1[kLanes];
};

// Hit `index` of lane l's list into its planes (`second`: the planes of the hit after
// the next), as the reference's CompositeSurfaceHits would composite it (fog included),
// or t = ∞ where the list has no such hit.
void LoadHit(const MarchContext &ctx, LaneState &s, int l, int32_t index, bool second) {
    float *t = second ? s.tHit1 : s.tHit;
    if (index >= s.hitCount[l]) {
        t[l] = std::numeric_limits<float>::infinity();
        return;
    }
    const SurfaceHit &h = s.hits[l]->hits[size_t(index)];
    glm::vec4 c = h.rgba;
    if (ctx.settings.fog > 0.0f) {
        const float fog = Fog(ctx, h.depth);
        c.r *= 1.0f - fog, c.g *= 1.0f - fog, c.b *= 1.0f - fog;
    }
    t[l] = h.t;
    if (second)
        s.hitR1[l] = c.r, s.hitG1[l] = c.g, s.hitB1[l] = c.b, s.hitA1[l] = c.a,
        s.hitDepth1[l] = h.depth;
    else
        s.hitR[l] = c.r, s.hitG[l] = c.g, s.hitB[l] = c.b, s.hitA[l] = c.a, s.hitDepth[l] = h.depth;
}

// Lane l's ray starts with `hits` (null: none): its first two into the planes.
void StartHits(const MarchContext &ctx, LaneState &s, int l, const SurfaceHits *hits) {
    s.hits[l] = hits;
    s.nextHit[l] = 0;
    s.hitCount[l] = hits ? int32_t(hits->hits.size()) : 0;
    LoadHit(ctx, s, l, 0, false);
    LoadHit(ctx, s, l, 1, true);
}

// The frame's constants as vectors.
struct Constants {
    VF scale, bias, s, lo, hi, w, loW, hiW, offset, tMin, tMax, alpha, col0, col1, col2;
    VF hiX, hiY, hiZ;
    VI baseMaxX, baseMaxY, baseMaxZ, nearMaxX, nearMaxY, nearMaxZ, strideY, strideZ;
    VI cellsX, cellsY, lastX, lastY, lastZ;
    VF earlyTermination, tBoundMax;
    VF spacingX, spacingY, spacingZ, stepZ, gradientScale;  // DVR: the gradient's constants
    // MIP (Packet::defer): v ≥ vSafe puts v/m above ε by the margin and t far above float's
    // smallest normal; v < vClampHi keeps v/m below u by the margin (the curve's plateau,
    // where PowF is not monotone).
    VF vSafe, vClampHi;
    bool wide;  // the volume is read through 64-bit offsets (UseWideOffsets)
};

// Channel ch's constants (depth groups: ch > 0 from groupMarch/groupView).
Constants MakeConstants(const PacketFrame &f, int ch) {
    const DF df;
    const DI di;
    const MarchContext &march = ch == 0 ? *f.march : *f.groupMarch[ch];
    const VoxelView &view = ch == 0 ? f.view : f.groupView[ch];
    const TransferFunctionConstants &tf = march.tf;
    const glm::ivec3 n = view.size;
    Constants c;
    c.scale = hn::Set(df, view.normScale), c.bias = hn::Set(df, view.normBias);
    c.s = hn::Set(df, tf.s), c.lo = hn::Set(df, tf.lo), c.hi = hn::Set(df, tf.hi);
    c.w = hn::Set(df, tf.w), c.loW = hn::Set(df, tf.lo - tf.w), c.hiW = hn::Set(df, tf.hi + tf.w);
    c.offset = hn::Set(df, tf.offset), c.tMin = hn::Set(df, tf.tMin), c.tMax = hn::Set(df, tf.tMax);
    c.alpha = hn::Set(df, tf.alpha);
    c.col0 = hn::Set(df, tf.color.r), c.col1 = hn::Set(df, tf.color.g);
    c.col2 = hn::Set(df, tf.color.b);
    c.hiX = hn::Set(df, float(n.x - 1)), c.hiY = hn::Set(df, float(n.y - 1));
    c.hiZ = hn::Set(df, float(n.z - 1));
    // (An axis of one voxel: base voxel 0, weight 0, and a stride of 0 so that the
    // "next" row or plane is the same one, as the reference's clamp reads it.)
    c.baseMaxX = hn::Set(di, std::max(n.x - 2, 0)), c.baseMaxY = hn::Set(di, std::max(n.y - 2, 0));
    c.baseMaxZ = hn::Set(di, std::max(n.z - 2, 0));
    c.nearMaxX = hn::Set(di, n.x - 1), c.nearMaxY = hn::Set(di, n.y - 1);
    c.nearMaxZ = hn::Set(di, n.z - 1);
    c.strideY = hn::Set(di, n.y > 1 ? n.x : 0);
    c.strideZ = hn::Set(di, n.z > 1 ? int32_t(uint32_t(n.x) * uint32_t(n.y)) : 0);  // (mod 2^32)
    c.cellsX = hn::Set(di, f.cells.x), c.cellsY = hn::Set(di, f.cells.y);
    c.lastX = hn::Set(di, f.cells.x - 1), c.lastY = hn::Set(di, f.cells.y - 1);
    c.lastZ = hn::Set(di, f.cells.z - 1);
    c.earlyTermination = hn::Set(df, f.march->settings.earlyTermination);
    c.tBoundMax = hn::Set(df, f.tBoundMax);
    c.spacingX = hn::Set(df, march.spacing.x), c.spacingY = hn::Set(df, march.spacing.y);
    c.spacingZ = hn::Set(df, march.spacing.z), c.stepZ = hn::Set(df, march.gradientStepZ);
    c.gradientScale = hn::Set(df, march.gradientScale);
    const float m = 4.0f * kPowMonotoneMargin;
    c.vSafe = hn::Set(
        df, tf.e > 0.0f ? tf.offset * std::max(tf.tMin * (1.0f + m), std::exp2(-120.0f / tf.e))
                        : kInfinity);
    c.vClampHi = hn::Set(df, tf.offset * tf.tMax / (1.0f + m));
    c.wide = UseWideOffsets(view);
    return c;
}

// Steps 1–2 of the transfer function (EvaluateIntensity) per lane: the scaled value v
// (*v) and the lanes the thresholds keep.
HWY_INLINE MF ThresholdVec(const TransferFunctionConstants &tf, const Constants &c, VF x, VF *v) {
    const DF df;
    const VF u = tf.invert ? hn::Sub(hn::Set(df, 1.0f), hn::Mul(c.s, x)) : hn::Mul(c.s, x);
    *v = u;
    MF reject = hn::Lt(u, c.loW);
    if (tf.hi < 1.0f) reject = hn::Or(reject, hn::Gt(u, c.hiW));
    return hn::Not(reject);
}

// Steps 3–5: the curve value t of the scaled value v; g, the gradient magnitude, is read
// only with a boundary term (step 4).
HWY_INLINE VF CurveVec(const TransferFunctionConstants &tf, const Constants &c, VF u, VF g) {
    const DF df;
    if (tf.w > 0.0f) {
        VF rampLo = hn::Mul(u, hn::Div(hn::Add(hn::Sub(u, c.lo), c.w), c.w));
        VF ramped = hn::IfThenElse(hn::Lt(u, c.lo), rampLo, u);
        if (tf.hi < 1.0f) {
            VF rampHi = hn::Mul(u, hn::Div(hn::Sub(hn::Add(c.hi, c.w), u), c.w));
            ramped =
                hn::IfThenElse(hn::And(hn::Not(hn::Lt(u, c.lo)), hn::Gt(u, c.hi)), rampHi, ramped);
        }
        u = ramped;
    }
    // Clamp of core/math.h: v < lo ? lo : (v > hi ? hi : v).
    auto clamp = [](VF v, VF lo, VF hi) {
        return hn::IfThenElse(hn::Lt(v, lo), lo, hn::IfThenElse(hn::Gt(v, hi), hi, v));
    };
    if (tf.boundary > 0.0f)
        u = hn::Mul(u, clamp(hn::Div(g, hn::Set(df, tf.boundary)), hn::Zero(df),
                             hn::Set(df, 1.0f + 10.0f * tf.boundary)));
    VF q = hn::Div(u, c.offset);
    q = hn::IfThenElse(hn::Lt(q, c.tMin), c.tMin, hn::IfThenElse(hn::Gt(q, c.tMax), c.tMax, q));
    return PowVec(df, q, tf.e);
}

// Steps 6–7 (SampleColor, not solid) per lane: premultiplied colour and alpha.
HWY_INLINE void ColorVec(const TransferFunctionConstants &tf, const Constants &c, VF t, VF *r,
                         VF *g, VF *b, VF *a) {
    const DF df;
    const VF one = hn::Set(df, 1.0f);
    VF tp = PowVec(df, t, tf.p);
    VF as = tf.k == 1.0f ? tp : hn::Sub(one, PowVec(df, hn::Sub(one, tp), tf.k));
    VF f = tf.colorByT ? hn::Mul(as, t) : as;
    *r = hn::Mul(c.alpha, hn::Mul(c.col0, f));
    *g = hn::Mul(c.alpha, hn::Mul(c.col1, f));
    *b = hn::Mul(c.alpha, hn::Mul(c.col2, f));
    *a = hn::Mul(c.alpha, as);
}

// The t of the last sample certainly inside the cube of cells [c − km1, c + km1] per
// axis (clipped to the grid, whose first and last cells extend to infinity; cells of
// 2^kShift voxels), as the first sample after it: max(j + 1, jB + 1), or n when the ray
// never leaves the cube.
template <int kShift>
HWY_INLINE VI JumpVec(const LaneState &s, const Constants &c, VI j, VI n, VI cx, VI cy, VI cz,
                      VI km1) {
    const DF df;
    const DI di;
    const VF inf = hn::Set(df, std::numeric_limits<float>::infinity());
    const VI one = hn::Set(di, 1);
    const VF margin = hn::Set(df, kFaceMargin);
    auto axis = [&](VI cell, VI last, const float *o, const float *d, const float *inv) {
        const VF dv = hn::Load(df, d), ov = hn::Load(df, o), iv = hn::Load(df, inv);
        const MF pos = hn::Gt(dv, hn::Zero(df)), neg = hn::Lt(dv, hn::Zero(df));
        const VI hiCell = hn::Add(cell, km1), loCell = hn::Sub(cell, km1);
        const MF finite = hn::Or(hn::And(pos, hn::RebindMask(df, hn::Lt(hiCell, last))),
                                 hn::And(neg, hn::RebindMask(df, hn::Gt(loCell, hn::Zero(di)))));
        const VI faceCell = hn::IfThenElse(hn::RebindMask(di, pos), hn::Add(hiCell, one), loCell);
        const VF face = hn::ConvertTo(df, hn::ShiftLeft<kShift>(faceCell));  // × the cell size
        const VF tn = hn::Mul(hn::Sub(face, ov), iv);
        return hn::IfThenElse(finite, hn::Sub(tn, hn::Mul(margin, hn::Abs(iv))), inf);
    };
    VF hiT =
        hn::Min(axis(cx, c.lastX, s.ox, s.dx, s.ix),
                hn::Min(axis(cy, c.lastY, s.oy, s.dy, s.iy), axis(cz, c.lastZ, s.oz, s.dz, s.iz)));
    const VF t0 = hn::Load(df, s.t0), dt = hn::Load(df, s.dt);
    // floor((hi − t0)/Δt − ½), clamped to [−1, n] before the conversion.
    VF b = hn::Floor(hn::Sub(hn::Div(hn::Sub(hiT, t0), dt), hn::Set(df, 0.5f)));
    b = hn::Min(hn::Max(b, hn::Set(df, -1.0f)), hn::ConvertTo(df, n));
    VI jump = hn::Max(hn::Add(j, one), hn::Add(hn::ConvertTo(di, b), one));
    return hn::IfThenElse(hn::RebindMask(di, hn::Eq(hiT, inf)), n, jump);
}

// N rays in flight as vectors: loaded from a LaneState, stepped, stored back.
template <typename T, bool kDvr>
struct Packet {
    // DVR skips by sub-cells (4³ voxels), MIP by cells (8³): finer cells paid off for DVR
    // (−7%) and not for MIP (+5%), which compares against each cell's bound.
    static constexpr int kShift = kDvr ? kSubcellShift : kMacrocellShift;
    const PacketFrame &f;
    const Constants &c;  // channel 0's (and the grid's)
    const TransferFunctionConstants &tf;
    const Constants *cs;  // per channel (depth groups; cs[0] is c)
    LaneState &s;
    const bool counting, linear, wantSurface, monotone, withHits;
    // MIP: a sample whose v is clearly above the lane's best (by 3 × kPowMonotoneMargin,
    // unclamped, t safely positive) is the new maximum whatever PowF rounds, so its curve
    // value and colour can wait until a sample comes near it or the packet stops (Settle):
    // a ray climbing a bright blob then evaluates the curve about once instead of per step.
    // The colour can wait because with α power 1 and no opacity correction it rises with t,
    // so the per-component maximum is the colour of the maximum.
    const bool defer;
    MI deferred;
    const Fetch<T> fetch;
    const VF half, one, inf, margin;
    // The lanes' rays.
    VI j, n;
    MI skippable, running;
    VF ox, oy, oz, dx, dy, dz, t0, dt, depth0, depthPerT;
    // What they have gathered (LaneState's fields of the same names).
    VF c0, c1, c2, c3, depth, surface, best, bestV, bestT, bx, by, bz, vBest, tHit, guess;
    uint64_t steps = 0, laneSteps = 0, taken = 0;

    Packet(const PacketFrame &frame, const Constants *constants, LaneState &state, bool count)
        : f(frame),
          c(constants[0]),
          tf(frame.march->tf),
          cs(constants),
          s(state),
          counting(count),
          linear(frame.view.interpolation == Interpolation::Linear),
          wantSurface(frame.march->settings.surfaceDepth),
          // t is monotone in v (MarchLanes, step 3) without a soft ramp or boundary term.
          monotone(tf.w == 0.0f && tf.boundary == 0.0f && tf.offset > 0.0f && tf.e > 0.0f &&
                   tf.p > 0.0f && tf.k > 0.0f),
          withHits(frame.surfaces != nullptr),
          defer(!kDvr && monotone && !wantSurface && tf.p == 1.0f && tf.k == 1.0f && tf.colorByT &&
                tf.e >= 0.1f && tf.e <= 100.0f),
          fetch(
              MakeFetch<T>(frame.view.data, frame.view.size, frame.view.bytes, constants[0].wide)),
          half(hn::Set(DF(), 0.5f)),
          one(hn::Set(DF(), 1.0f)),
          inf(hn::Set(DF(), std::numeric_limits<float>::infinity())),
          margin(hn::Set(DF(), kPowMonotoneMargin)) {
        const DF df;
        const DI di;
        j = hn::Load(di, s.j), n = hn::Load(di, s.n);
        skippable = hn::Ne(hn::Load(di, s.canSkip), hn::Zero(di));
        running = hn::Lt(j, n);
        ox = hn::Load(df, s.ox), oy = hn::Load(df, s.oy), oz = hn::Load(df, s.oz);
        dx = hn::Load(df, s.dx), dy = hn::Load(df, s.dy), dz = hn::Load(df, s.dz);
        t0 = hn::Load(df, s.t0), dt = hn::Load(df, s.dt);
        depth0 = hn::Load(df, s.depth0), depthPerT = hn::Load(df, s.depthPerT);
        c0 = hn::Load(df, s.c0), c1 = hn::Load(df, s.c1), c2 = hn::Load(df, s.c2);
        c3 = hn::Load(df, s.c3);
        depth = hn::Load(df, s.depth), surface = hn::Load(df, s.surface);
        best = hn::Load(df, s.best), bestV = hn::Load(df, s.bestV), bestT = hn::Load(df, s.bestT);
        bx = hn::Load(df, s.bx), by = hn::Load(df, s.by), bz = hn::Load(df, s.bz);
        vBest = hn::Load(df, s.vBest);
        tHit = hn::Load(df, s.tHit);
        guess = hn::Load(df, s.guess);
        deferred = hn::Ne(hn::Load(di, s.deferred), hn::Zero(di));
    }

    // MIP: the sample (v, t, p) becomes the brightest of the lanes in `m` (best, its t,
    // is the caller's).
    FLUORAY_PACKET_INLINE void TakeBest(MF m, VF v, VF t, VF px, VF py, VF pz) {
        bestV = hn::IfThenElse(m, v, bestV);
        vBest = hn::IfThenElse(m, v, vBest);
        bestT = hn::IfThenElse(m, t, bestT);
        bx = hn::IfThenElse(m, px, bx);
        by = hn::IfThenElse(m, py, by);
        bz = hn::IfThenElse(m, pz, bz);
    }

    // MIP, lanes in `m` whose best waits: its curve value and colour, as the reference
    // computed them when that sample came (t depends on v alone).
    HWY_NOINLINE void Settle(MI m) {
        const DF df;
        const MF mf = hn::RebindMask(df, m);
        const VF tb = CurveVec(tf, c, vBest, hn::Zero(df));
        VF r, g, b, a;
        ColorVec(tf, c, tb, &r, &g, &b, &a);
        best = hn::IfThenElse(mf, tb, best);
        c0 = hn::IfThenElse(mf, hn::Max(c0, r), c0), c1 = hn::IfThenElse(mf, hn::Max(c1, g), c1);
        c2 = hn::IfThenElse(mf, hn::Max(c2, b), c2), c3 = hn::IfThenElse(mf, hn::Max(c3, a), c3);
        deferred = hn::AndNot(m, deferred);
    }

    size_t Running() const { return hn::CountTrue(DI(), running); }

    // Back to the LaneState; ended rays get j = n.
    void Store(PacketStats *stats) {
        const DF df;
        const DI di;
        if (stats)
            stats->steps += steps, stats->laneSteps += laneSteps, stats->samplesTaken += taken;
        if (defer && !hn::AllFalse(di, deferred)) Settle(deferred);
        hn::Store(hn::VecFromMask(di, deferred), di, s.deferred);
        hn::Store(hn::IfThenElse(running, j, n), di, s.j);
        hn::Store(c0, df, s.c0), hn::Store(c1, df, s.c1), hn::Store(c2, df, s.c2);
        hn::Store(c3, df, s.c3);
        hn::Store(depth, df, s.depth), hn::Store(surface, df, s.surface);
        hn::Store(best, df, s.best), hn::Store(bestV, df, s.bestV), hn::Store(bestT, df, s.bestT);
        hn::Store(bx, df, s.bx), hn::Store(by, df, s.by), hn::Store(bz, df, s.bz);
        hn::Store(vBest, df, s.vBest);
    }

    // DVR with meshes: the lanes in `due` composite their hits before t, one hit per lane
    // at a time in SIMD: CompositeSurfaceHits's step (the reference's) lane for lane, the
    // same operations in the same order; a lane whose alpha reaches the early termination
    // stops. (Per lane in scalar code, with the packet stored and reloaded around it, this
    // cost a third of the mesh's extra time in the benchmark frame.) Inlined into the step:
    // an out-of-line call takes the packet's address, and the step then keeps its vectors
    // in memory, frames without meshes too (the DVR benchmark frame: 370 → 357 CPU ms).
    FLUORAY_PACKET_INLINE void CompositeHits(MF due, VF t) {
        const DF df;
        const DI di;
        const VF alphaSurface = hn::Set(df, kSurfaceAlpha);
        do {
            const VF r = hn::Load(df, s.hitR), g = hn::Load(df, s.hitG), b = hn::Load(df, s.hitB),
                     a = hn::Load(df, s.hitA), d = hn::Load(df, s.hitDepth);
            if (wantSurface)
                surface = hn::IfThenElse(
                    hn::And(due, hn::And(hn::Eq(surface, inf), hn::Ge(a, alphaSurface))), d,
                    surface);
            const VF transmit = hn::Sub(one, c3);
            c0 = hn::IfThenElse(due, hn::Add(c0, hn::Mul(transmit, r)), c0);
            c1 = hn::IfThenElse(due, hn::Add(c1, hn::Mul(transmit, g)), c1);
            c2 = hn::IfThenElse(due, hn::Add(c2, hn::Mul(transmit, b)), c2);
            c3 = hn::IfThenElse(due, hn::Add(c3, hn::Mul(transmit, a)), c3);
            depth = hn::IfThenElse(hn::And(due, hn::And(hn::Eq(depth, inf), hn::Gt(c3, half))), d,
                                   depth);
            const MF stop = hn::And(due, hn::Ge(c3, c.earlyTermination));
            running = hn::AndNot(hn::RebindMask(di, stop), running);
            // The others move on to their next hit, which may be due too: the second
            // planes into the first, and where the list has more, its next into the second.
            const MF advance = hn::AndNot(stop, due);
            if (hn::AllFalse(df, advance)) return;
            float *first[5] = {s.hitR, s.hitG, s.hitB, s.hitA, s.hitDepth};
            const float *second[5] = {s.hitR1, s.hitG1, s.hitB1, s.hitA1, s.hitDepth1};
            for (int k = 0; k < 5; ++k)
                hn::Store(hn::IfThenElse(advance, hn::Load(df, second[k]), hn::Load(df, first[k])),
                          df, first[k]);
            const VF t1 = hn::Load(df, s.tHit1);
            tHit = hn::IfThenElse(advance, t1, tHit);
            hn::Store(tHit, df, s.tHit);
            hn::Store(hn::IfThenElse(advance, inf, t1), df, s.tHit1);
            const MI step = hn::RebindMask(di, advance);
            const VI next =
                hn::Add(hn::Load(di, s.nextHit), hn::IfThenElseZero(step, hn::Set(di, 1)));
            hn::Store(next, di, s.nextHit);
            const MI more =
                hn::And(step, hn::Lt(hn::Add(next, hn::Set(di, 1)), hn::Load(di, s.hitCount)));
            if (!hn::AllFalse(di, more)) {
                uint8_t bits[8] = {};  // (StoreMaskBits writes (lanes + 7) / 8 of them)
                hn::StoreMaskBits(di, more, bits);
                uint64_t m = 0;
                std::memcpy(&m, bits, (hn::MaxLanes(di) + 7) / 8);
                for (; m; m &= m - 1) {
                    const int l = __builtin_ctzll(m);
                    LoadHit(*f.march, s, l, s.nextHit[l] + 1, true);
                }
            }
            due = hn::And(advance, hn::Lt(tHit, t));
        } while (!hn::AllFalse(df, due));
    }

    // DVR shading and boundary (IntegrateDvr's, EvaluateSample's in a depth group): one
    // channel's CentralDifference (raymarch/integrator.h) at p, per lane (glm's operations:
    // p ± (1, 0, 0) leaves y and z as they are).
    HWY_NOINLINE void GradientVec(const Fetch<T> &ft, const Constants &cc, VF px, VF py, VF pz,
                                  VF *gx, VF *gy, VF *gz) const {
        auto sample = [&](VF x, VF y, VF z) {
            if (!linear)
                return SampleNearestVec(ft, x, y, z, cc.nearMaxX, cc.nearMaxY, cc.nearMaxZ,
                                        cc.strideY, cc.strideZ);
            VF qx, qy, qz;
            VI ix, iy, iz;
            ClampAxisVec(x, cc.hiX, cc.baseMaxX, &qx, &ix);
            ClampAxisVec(y, cc.hiY, cc.baseMaxY, &qy, &iy);
            ClampAxisVec(z, cc.hiZ, cc.baseMaxZ, &qz, &iz);
            return SampleLinearVec(ft, qx, qy, qz, ix, iy, iz, cc.strideY, cc.strideZ);
        };
        *gx = hn::Sub(sample(hn::Sub(px, one), py, pz), sample(hn::Add(px, one), py, pz));
        *gy = hn::Sub(sample(px, hn::Sub(py, one), pz), sample(px, hn::Add(py, one), pz));
        *gz = hn::Sub(sample(px, py, hn::Sub(pz, cc.stepZ)), sample(px, py, hn::Add(pz, cc.stepZ)));
    }

    // DVR shading: channel m's headlight factor of the gradient, per lane; 1 where the
    // neighbourhood is flat (no normal: left unshaded).
    FLUORAY_PACKET_INLINE VF HeadlightVec(const MarchContext &m, const Constants &cc, VF gx, VF gy,
                                          VF gz) const {
        const DF df;
        const VF nx = hn::Mul(gx, cc.spacingX), ny = hn::Mul(gy, cc.spacingY),
                 nz = hn::Mul(gz, cc.spacingZ);
        const VF len =
            hn::Sqrt(hn::Add(hn::Add(hn::Mul(nx, nx), hn::Mul(ny, ny)), hn::Mul(nz, nz)));
        const VF dot = hn::Add(hn::Add(hn::Mul(hn::Load(df, s.wx), hn::Div(nx, len)),
                                       hn::Mul(hn::Load(df, s.wy), hn::Div(ny, len))),
                               hn::Mul(hn::Load(df, s.wz), hn::Div(nz, len)));
        const VF lambda = hn::Abs(dot);
        // HeadlightShading (raymarch/integrator.cpp), ks = 1.
        const float a = m.shadingAmbient;
        const VF av = hn::Set(df, a);
        const VF pp = hn::Add(hn::Add(hn::Set(df, 0.3f), hn::Mul(hn::Set(df, 0.7f), lambda)),
                              PowVec(df, lambda, m.shadingSpecular));
        const VF shade = a < 1.0f ? hn::Sub(hn::Add(hn::Mul(av, pp), one), av)
                                  : hn::Add(hn::Mul(hn::Set(df, a - 1.0f), lambda),
                                            hn::Mul(hn::Set(df, 2.0f - a), pp));
        return hn::IfThenElse(hn::Gt(len, hn::Zero(df)), shade, one);
    }

    // DVR fog (raymarch/integrator.h Fog) at eye depth d, per lane.
    FLUORAY_PACKET_INLINE VF FogVec(VF d) const {
        const DF df;
        const MarchContext &m = *f.march;
        if (m.fogFold) d = hn::Abs(hn::Sub(d, hn::Set(df, m.fogEye)));
        VF z = hn::Div(hn::Sub(d, hn::Set(df, m.fogStart)), hn::Set(df, m.fogEnd - m.fogStart));
        z = hn::IfThenElse(hn::Lt(z, hn::Zero(df)), hn::Zero(df),
                           hn::IfThenElse(hn::Gt(z, one), one, z));  // Saturate
        const VF a = hn::Mul(hn::Set(df, 2.5f), z);
        const VF fog = hn::Sub(one, ExpVec(df, hn::Mul(hn::Neg(a), a)));
        return hn::Mul(fog, hn::Set(df, m.settings.fog));
    }

    // DVR: channel m's sample value x at p composited onto the lanes in `live` (the
    // reference's loop body: thresholds, gradient, curve, colour, shading, fog, surface
    // depth, "over", depth).
    FLUORAY_PACKET_INLINE void CompositeDvr(const Constants &cc, const MarchContext &m,
                                            const Fetch<T> &ft, VF x, VF px, VF py, VF pz, VF here,
                                            MF live) {
        const DF df;
        const TransferFunctionConstants &tfc = m.tf;
        VF v;
        const MF pass = hn::And(ThresholdVec(tfc, cc, x, &v), live);
        if (hn::AllFalse(df, pass)) return;  // every sample rejected
        // The gradient, for shading or the boundary term.
        VF gx = hn::Zero(df), gy = gx, gz = gx, gm = gx;
        if (m.needGradient) GradientVec(ft, cc, px, py, pz, &gx, &gy, &gz);
        if (tfc.boundary > 0.0f) {  // its magnitude only for the boundary term (step 4)
            gm = hn::Mul(
                cc.gradientScale,
                hn::Sqrt(hn::Add(hn::Add(hn::Mul(gx, gx), hn::Mul(gy, gy)), hn::Mul(gz, gz))));
        }
        const VF tt = CurveVec(tfc, cc, v, gm);
        VF r, g, b, a;
        ColorVec(tfc, cc, tt, &r, &g, &b, &a);
        if (m.shading) {
            const VF k = HeadlightVec(m, cc, gx, gy, gz);
            r = hn::Mul(r, k), g = hn::Mul(g, k), b = hn::Mul(b, k);
        }
        // Fog (a depth group's reference has none: IntegrateRayDepthGroup).
        if (!f.group && m.settings.fog > 0.0f) {
            const VF k = hn::Sub(one, FogVec(here));
            r = hn::Mul(r, k), g = hn::Mul(g, k), b = hn::Mul(b, k);
        }
        if (wantSurface) {
            MF first =
                hn::And(hn::And(pass, hn::Eq(surface, inf)),
                        hn::Ge(hn::Mul(hn::Mul(tt, tt), cc.alpha), hn::Set(df, kSurfaceAlpha)));
            surface = hn::IfThenElse(first, here, surface);
        }
        // Front-to-back "over" on premultiplied colour.
        const VF transmit = hn::Sub(one, c3);
        c0 = hn::IfThenElse(pass, hn::Add(c0, hn::Mul(transmit, r)), c0);
        c1 = hn::IfThenElse(pass, hn::Add(c1, hn::Mul(transmit, g)), c1);
        c2 = hn::IfThenElse(pass, hn::Add(c2, hn::Mul(transmit, b)), c2);
        c3 = hn::IfThenElse(pass, hn::Add(c3, hn::Mul(transmit, a)), c3);
        const MF passes = hn::And(pass, hn::And(hn::Eq(depth, inf), hn::Gt(c3, half)));
        depth = hn::IfThenElse(passes, here, depth);
    }

    // One sample (or jump) of every running lane.
    FLUORAY_PACKET_INLINE void Step() {
        const DF df;
        const DI di;
        ++steps;
        if (counting) laneSteps += hn::CountTrue(di, running);
        // 1. The sample of each lane on the reference's grid, and its macrocell.
        const VF t = hn::Add(t0, hn::Mul(hn::Add(hn::ConvertTo(df, j), half), dt));
        if (kDvr && withHits) {
            // Surfaces before this sample first (IntegrateRay: hits with t_hit < t).
            const MF due = hn::And(hn::RebindMask(df, running), hn::Lt(tHit, t));
            if (!hn::AllFalse(df, due)) CompositeHits(due, t);
        }
        const VF px = hn::Add(ox, hn::Mul(t, dx)), py = hn::Add(oy, hn::Mul(t, dy)),
                 pz = hn::Add(oz, hn::Mul(t, dz));
        VF qx, qy, qz;
        VI ix, iy, iz;
        ClampAxisVec(px, c.hiX, c.baseMaxX, &qx, &ix);
        ClampAxisVec(py, c.hiY, c.baseMaxY, &qy, &iy);
        ClampAxisVec(pz, c.hiZ, c.baseMaxZ, &qz, &iz);
        const VI cx = hn::ShiftRight<kShift>(ix), cy = hn::ShiftRight<kShift>(iy),
                 cz = hn::ShiftRight<kShift>(iz);
        const VI cell = hn::Add(cx, hn::Mul(c.cellsX, hn::Add(cy, hn::Mul(c.cellsY, cz))));

        // 2. Which lanes sample and which jump.
        MI skip, live;
        VI km1;
        MF pending = hn::FirstN(df, 0);  // MIP: a surface depth is still wanted
        if constexpr (kDvr) {
            // The cell's byte of the 32-bit word that holds it (little endian).
            const VI word = hn::GatherIndex(di, reinterpret_cast<const int32_t *>(f.emptyDistance),
                                            hn::ShiftRight<2>(cell));
            const VI k = hn::And(hn::Shr(word, hn::ShiftLeft<3>(hn::And(cell, hn::Set(di, 3)))),
                                 hn::Set(di, 0xFF));
            skip = hn::And(hn::Gt(k, hn::Zero(di)), skippable);
            km1 = hn::Sub(k, hn::Set(di, 1));
        } else {
            // A cell is dead when its bound on t is at most the lane's maximum (ties keep the
            // first sample), unless a surface depth is still wanted.
            const VF bound = hn::GatherIndex(df, f.tBound, cell);
            if (wantSurface) pending = hn::Eq(surface, inf);
            // A cell below the lane's guess is skipped too: if the ray's maximum reaches the
            // guess, no sample of that cell could be it (TileQueue; a ray whose maximum falls
            // short is marched again, in MarchTileTyped).
            MF dead = hn::And(hn::Or(hn::Le(bound, best), hn::Lt(bound, guess)), hn::Not(pending));
            skip = hn::And(hn::RebindMask(di, dead), skippable);
            km1 = hn::Zero(di);
        }
        live = hn::AndNot(skip, running);
        // (skip is not masked by running: lanes that ended or idle still step, harmlessly,
        // so that the next sample's address never waits on this sample's result.)

        // 3. The live lanes' samples: the reference's loop body, per lane.
        MI ended = hn::FirstN(di, 0);  // lanes that stop after this sample
        VF x = hn::Zero(df);
        if (!hn::AllFalse(di, live)) {
            VF raw = linear ? SampleLinearVec(fetch, qx, qy, qz, ix, iy, iz, c.strideY, c.strideZ)
                            : SampleNearestVec(fetch, px, py, pz, c.nearMaxX, c.nearMaxY,
                                               c.nearMaxZ, c.strideY, c.strideZ);
            x = hn::Add(hn::Mul(raw, c.scale), c.bias);
            if constexpr (!kDvr) {
                // t is monotone in v up to core/pow.h's margin, and the colour in t: a
                // sample whose v is at most MipSkipBelow of the lane's maximum can change
                // neither the maximum nor the per-component maximum colour. Only the rest
                // need the curve.
                if (monotone) {
                    const VF u = tf.invert ? hn::Sub(one, hn::Mul(c.s, x)) : hn::Mul(c.s, x);
                    // MipSkipBelow per lane.
                    const VF below = hn::Sub(vBest, hn::Mul(hn::Abs(vBest), margin));
                    const MF cand =
                        hn::And(hn::RebindMask(df, live), hn::Or(hn::Gt(u, below), pending));
                    live = hn::RebindMask(di, cand);
                }
            }
        }
        if constexpr (kDvr) {
            if (!hn::AllFalse(di, live)) {
                if (counting) taken += hn::CountTrue(di, live);
                const VF here = hn::Add(depth0, hn::Mul(t, depthPerT));
                const MF liveF = hn::RebindMask(df, live);
                CompositeDvr(c, *f.march, fetch, x, px, py, pz, here, liveF);
                // Depth groups: the other channels at the same position, in list order.
                for (int ch = 1; ch < f.channels; ++ch) {
                    const Fetch<T> more = MakeFetch<T>(f.groupView[ch].data, f.groupView[ch].size,
                                                       f.groupView[ch].bytes, cs[ch].wide);
                    const VF raw =
                        linear ? SampleLinearVec(more, qx, qy, qz, ix, iy, iz, c.strideY, c.strideZ)
                               : SampleNearestVec(more, px, py, pz, c.nearMaxX, c.nearMaxY,
                                                  c.nearMaxZ, c.strideY, c.strideZ);
                    CompositeDvr(cs[ch], *f.groupMarch[ch], more,
                                 hn::Add(hn::Mul(raw, cs[ch].scale), cs[ch].bias), px, py, pz, here,
                                 liveF);
                }
                // (After every channel of the step, as the depth group's reference.)
                ended = hn::RebindMask(di, hn::And(liveF, hn::Ge(c3, c.earlyTermination)));
            }
        } else if (!hn::AllFalse(di, live)) {
            if (counting) taken += hn::CountTrue(di, live);
            VF v;
            MF pass = hn::And(ThresholdVec(tf, c, x, &v), hn::RebindMask(df, live));
            if (defer && !hn::AllFalse(df, pass)) {
                // Clearly the new maximum: the best's position, its t later.
                const VF above = hn::Mul(vBest, hn::Set(df, 1.0f + 3.0f * kPowMonotoneMargin));
                const MF clearly = hn::And(hn::And(pass, hn::Ge(v, above)),
                                           hn::And(hn::Ge(v, c.vSafe), hn::Lt(v, c.vClampHi)));
                if (!hn::AllFalse(df, clearly)) {
                    TakeBest(clearly, v, t, px, py, pz);
                    deferred = hn::Or(deferred, hn::RebindMask(di, clearly));
                    pass = hn::AndNot(clearly, pass);
                }
                // The others compare with their best's t: settle it first.
                const MI near = hn::And(hn::RebindMask(di, pass), deferred);
                if (!hn::AllFalse(di, near)) Settle(near);
            }
            if (!hn::AllFalse(df, pass)) {                       // (else every sample was rejected)
                const VF tt = CurveVec(tf, c, v, hn::Zero(df));  // (MIP: no boundary term)
                VF r, g, b, a;
                ColorVec(tf, c, tt, &r, &g, &b, &a);
                const VF here = hn::Add(depth0, hn::Mul(t, depthPerT));
                c0 = hn::IfThenElse(pass, hn::Max(c0, r), c0);
                c1 = hn::IfThenElse(pass, hn::Max(c1, g), c1);
                c2 = hn::IfThenElse(pass, hn::Max(c2, b), c2);
                c3 = hn::IfThenElse(pass, hn::Max(c3, a), c3);
                if (wantSurface) {
                    MF first = hn::And(
                        hn::And(pass, pending),
                        hn::Ge(hn::Mul(hn::Mul(tt, tt), c.alpha), hn::Set(df, kSurfaceAlpha)));
                    surface = hn::IfThenElse(first, here, surface);
                    pending = hn::Eq(surface, inf);
                }
                // The brightest sample (first one on ties) carries depth and the attribute.
                const MF better = hn::And(pass, hn::Gt(tt, best));
                best = hn::IfThenElse(better, tt, best);
                TakeBest(better, v, t, px, py, pz);
                // No later sample can beat the bound of the whole volume.
                const MF done =
                    hn::And(hn::And(hn::Gt(best, hn::Zero(df)), hn::Ge(best, c.tBoundMax)),
                            hn::Not(pending));
                ended = hn::RebindMask(di, hn::And(done, hn::RebindMask(df, live)));
            }
        }

        // 4. Advance: the next sample, a jump, or the end.
        VI next = hn::Add(j, hn::Set(di, 1));
        if (!hn::AllFalse(di, skip))
            next = hn::IfThenElse(skip, JumpVec<kShift>(s, c, j, n, cx, cy, cz, km1), next);
        next = hn::Min(next, n);
        j = next;
        running = hn::AndNot(ended, hn::And(running, hn::Lt(j, n)));
    }
};

// Steps the packets of `states` together (their loads overlap: one packet's gathers
// proceed while the other's wait) until one of them has at most keep[i] rays running.
template <typename T, bool kDvr, size_t kPackets>
void MarchLanes(const PacketFrame &f, const Constants *c, LaneState *states, const size_t *keep,
                PacketStats *stats) {
    if constexpr (kPackets == 1) {
        Packet<T, kDvr> a(f, c, states[0], stats != nullptr);
        while (a.Running() > keep[0]) a.Step();
        a.Store(stats);
    } else {
        Packet<T, kDvr> a(f, c, states[0], stats != nullptr), b(f, c, states[1], stats != nullptr);
        while (a.Running() > keep[0] && b.Running() > keep[1]) {
            a.Step();
            b.Step();
        }
        a.Store(stats);
        b.Store(stats);
    }
}

// The tile's pixel q, as a (x, y) and an index of the image.
struct TilePixels {
    ROI tile;
    int width;
    int Count() const { return (tile.x1 - tile.x0) * (tile.y1 - tile.y0); }
    int X(int q) const { return tile.x0 + q % width; }
    int Y(int q) const { return tile.y0 + q / width; }
};

// MIP speculation. A ray's maximum is usually close to its neighbours', so a ray starts
// with a guess g = kMipGuessFraction · (the smaller maximum of its two finished
// neighbours, above and below) and skips every cell whose bound is below g. If the ray's
// maximum reaches g, nothing skipped could have been it or tied it (those samples are all
// below g), and the pixel is exactly the full march's; if not, the ray is marched again
// with no guess. Either way the image is the reference's; the guess only saves time.
// Rows go in three passes (0 mod 4, then 2 mod 4, then the odd rows) so that most rays
// find both neighbours, two rows or one row away, already finished.
constexpr float kMipGuessFraction = 0.5f;

struct TileQueue {
    TilePixels tp;
    bool phased = false;       // MIP: the three-pass row order and guesses
    int rowOrder[kTileSize];   // queue row → tile row
    std::vector<float> *done;  // MIP: per pixel q, the finished ray's maximum, or −1

    TileQueue(ROI tile, bool mip, std::vector<float> *doneScratch)
        : tp{tile, tile.x1 - tile.x0}, phased(mip), done(doneScratch) {
        const int rows = tile.y1 - tile.y0;
        int k = 0;
        if (!phased) {
            for (int y = 0; y < rows; ++y) rowOrder[k++] = y;
        } else {
            for (int y = 0; y < rows; y += 4) rowOrder[k++] = y;
            for (int y = 2; y < rows; y += 4) rowOrder[k++] = y;
            for (int y = 1; y < rows; y += 2) rowOrder[k++] = y;
            done->assign(size_t(tp.Count()), -1.0f);
        }
    }
    int Count() const { return tp.Count(); }
    // The pixel at queue rank k.
    int Pixel(int k) const { return rowOrder[k / tp.width] * tp.width + k % tp.width; }
    // The guess for pixel q (0: none).
    float Guess(int q) const {
        if (!phased) return 0.0f;
        const int y = q / tp.width, rows = tp.tile.y1 - tp.tile.y0;
        const int step = y % 4 == 0 ? 0 : y % 2 == 0 ? 2 : 1;
        if (step == 0) return 0.0f;
        float m = kInfinity;
        bool any = false;
        for (int ny : {y - step, y + step}) {
            if (ny < 0 || ny >= rows) continue;
            const float d = (*done)[size_t(q + (ny - y) * tp.width)];
            if (d < 0.0f) continue;
            m = std::min(m, d), any = true;
        }
        return any ? kMipGuessFraction * m : 0.0f;
    }
};

// Writes a ray's results (the layout of RenderChannel's images).
void WritePixel(ChannelImage *out, int x, int y, const PixelResult &px) {
    Image &img = out->image;
    size_t i = img.Index(x, y);
    img.SetPixel(x, y, px.rgba);
    img.depth[i] = px.depth;
    if (out->HasMipData()) {
        out->maxValue[i] = px.maxValue;
        out->attribute[i] = px.attribute;
    }
    if (!out->surfaceDepth.empty()) out->surfaceDepth[i] = px.surfaceDepth;
}

// Lane `l`'s ray, finished: its pixel's results.
template <typename T, bool kDvr>
PixelResult Finish(const PacketFrame &f, const LaneState &s, int l) {
    PixelResult px;
    px.rgba = glm::vec4(s.c0[l], s.c1[l], s.c2[l], s.c3[l]);
    px.surfaceDepth = s.surface[l];
    if constexpr (kDvr) {
        px.depth = s.depth[l];
        // Surfaces behind the last sample, unless the ray became opaque (IntegrateRay).
        // (Only a lane with hits left calls the reference's step: most have none by now.)
        if (s.nextHit[l] < s.hitCount[l] && px.rgba.a < f.march->settings.earlyTermination) {
            bool depthSet = px.depth != std::numeric_limits<float>::infinity();
            size_t next = size_t(s.nextHit[l]);
            CompositeSurfaceHits(s.hits[l], &next, std::numeric_limits<float>::infinity(), *f.march,
                                 &px.rgba, &px, &px.depth, &depthSet);
        }
    } else if (s.best[l] > 0.0f) {
        px.maxValue = s.best[l];
        px.depth = s.depth0[l] + s.bestT[l] * s.depthPerT[l];
        if (f.march->settings.mode == RenderMode::Cmip) {
            const VoxelGrid<T> grid(*f.march->volume);
            px.attribute =
                MipAttribute(*f.march, grid, s.bestV[l], glm::vec3(s.bx[l], s.by[l], s.bz[l]));
        }
    }
    return px;
}

// Puts pixel q's ray into lane l with the given MIP guess, or, for a ray that misses the
// volume, writes the pixel at once and returns false.
bool StartRay(const PacketFrame &f, const TileQueue &queue,
              const std::vector<SurfaceHits> *tileHits, int q, float guess, LaneState &s, int l,
              ChannelImage *out) {
    const MarchContext &ctx = *f.march;
    const float inf = std::numeric_limits<float>::infinity();
    const TilePixels &tp = queue.tp;
    const int x = tp.X(q), y = tp.Y(q);
    const Ray ray = ctx.camera.GenerateRay(x + 0.5, y + 0.5);
    const RaySetup r = SetupRay(ray, ctx);
    const SurfaceHits *hits = tileHits ? &(*tileHits)[size_t(q)] : nullptr;
    if (!r.hit) {
        // (Only the surfaces, if any: IntegrateRay does just that for a miss.)
        if (f.channels > 1)
            WritePixel(out, x, y, IntegrateRayDepthGroup(ray, *f.group, hits));
        else
            WritePixel(out, x, y, hits ? IntegrateRay(ray, ctx, hits) : PixelResult{});
        if (queue.phased) (*queue.done)[size_t(q)] = 0.0f;
        return false;
    }
    s.pixel[l] = q;
    StartHits(ctx, s, l, hits);
    s.ox[l] = r.oIndex.x, s.oy[l] = r.oIndex.y, s.oz[l] = r.oIndex.z;
    s.dx[l] = r.dIndex.x, s.dy[l] = r.dIndex.y, s.dz[l] = r.dIndex.z;
    s.wx[l] = ray.d.x, s.wy[l] = ray.d.y, s.wz[l] = ray.d.z;
    bool ok = true;  // no skipping for a direction this close to a face plane
    float *inv[3] = {&s.ix[l], &s.iy[l], &s.iz[l]};
    for (int a = 0; a < 3; ++a) {
        float d = r.dIndex[a];
        *inv[a] = d != 0.0f ? 1.0f / d : 0.0f;
        if (d != 0.0f && !(std::fabs(*inv[a]) < 1e20f)) ok = false;
    }
    s.canSkip[l] = ok ? -1 : 0;
    s.t0[l] = r.t0, s.dt[l] = r.dt;
    s.depth0[l] = r.depth0, s.depthPerT[l] = r.depthPerT;
    s.j[l] = 0, s.n[l] = r.samples;
    s.c0[l] = s.c1[l] = s.c2[l] = s.c3[l] = 0.0f;
    s.depth[l] = inf, s.surface[l] = inf;
    s.best[l] = s.bestV[l] = s.bestT[l] = 0.0f;
    s.bx[l] = s.by[l] = s.bz[l] = 0.0f;
    // Before any maximum, v ≤ 0 gives t = 0 when ε = 0, which changes nothing.
    s.vBest[l] = ctx.tf.tMin > 0.0f ? -inf : 0.0f;
    s.guess[l] = guess;
    s.deferred[l] = 0;
    return true;
}

// Puts the next ray of the queue that meets the volume into lane l (rays that miss are
// written at once), or makes the lane idle.
void Refill(const PacketFrame &f, const TileQueue &queue, const std::vector<SurfaceHits> *tileHits,
            int *next, LaneState &s, int l, ChannelImage *out) {
    while (*next < queue.Count()) {
        const int q = queue.Pixel((*next)++);
        if (StartRay(f, queue, tileHits, q, queue.Guess(q), s, l, out)) return;
    }
    // Idle: no samples, and a harmless ray (its positions clamp into the volume).
    s.pixel[l] = -1;
    StartHits(*f.march, s, l, nullptr);
    s.j[l] = s.n[l] = 0;
    s.ox[l] = s.oy[l] = s.oz[l] = s.dx[l] = s.dy[l] = s.dz[l] = 0.0f;
    s.wx[l] = s.wy[l] = s.wz[l] = 0.0f;
    s.ix[l] = s.iy[l] = s.iz[l] = 0.0f;
    s.t0[l] = 0.0f, s.dt[l] = 1.0f;
    s.canSkip[l] = 0;
    s.guess[l] = 0.0f;
    s.deferred[l] = 0;
}

template <typename T, bool kDvr>
void MarchTileTyped(const PacketFrame &f, ROI tile, ChannelImage *out, PacketStats *stats) {
    const size_t N = hn::Lanes(DF());
    Constants c[kMaxPacketChannels];
    for (int ch = 0; ch < f.channels; ++ch) c[ch] = MakeConstants(f, ch);
    thread_local std::vector<float> doneScratch;
    const TileQueue queue(tile, !kDvr, &doneScratch);
    const TilePixels &tp = queue.tp;
    // Two packets in flight, so that the gathers of one overlap the work of the other.
    LaneState s[2];
    // Mesh surfaces: the tile's rays traced first, as Embree packets (one list per pixel,
    // reused across the tiles a thread renders).
    thread_local std::vector<SurfaceHits> tileHitsScratch;
    const std::vector<SurfaceHits> *tileHits = nullptr;
    if (f.surfaces) {
        TraceTile(*f.surfaces, f.march->camera, tile, &tileHitsScratch);
        tileHits = &tileHitsScratch;
    }
    int next = 0;
    for (LaneState &p : s)
        for (size_t l = 0; l < N; ++l) Refill(f, queue, tileHits, &next, p, int(l), out);
    // Refill once a quarter of a packet's lanes are free (fewer stops, a fuller vector).
    const size_t batch = std::max<size_t>(1, N / 4);
    for (;;) {
        size_t busy[2] = {0, 0}, keep[2];
        for (int p = 0; p < 2; ++p)
            for (size_t l = 0; l < N; ++l) busy[p] += s[p].pixel[l] >= 0;
        if (busy[0] + busy[1] == 0) break;
        const bool more = next < tp.Count();
        for (int p = 0; p < 2; ++p) keep[p] = more ? busy[p] - std::min(batch, busy[p]) : 0;
        if (busy[0] && busy[1])
            MarchLanes<T, kDvr, 2>(f, c, s, keep, stats);
        else if (busy[0])
            MarchLanes<T, kDvr, 1>(f, c, &s[0], &keep[0], stats);
        else
            MarchLanes<T, kDvr, 1>(f, c, &s[1], &keep[1], stats);
        for (LaneState &p : s)
            for (size_t l = 0; l < N; ++l) {
                if (p.pixel[l] < 0 || p.j[l] < p.n[l]) continue;
                const int q = p.pixel[l];
                if (!kDvr && !(p.best[l] >= p.guess[l])) {
                    // The guess was too high: march the ray again without one.
                    if (stats) ++stats->retries;
                    StartRay(f, queue, tileHits, q, 0.0f, p, int(l), out);
                    continue;
                }
                if (queue.phased) (*queue.done)[size_t(q)] = p.best[l];
                WritePixel(out, tp.X(q), tp.Y(q), Finish<T, kDvr>(f, p, int(l)));
                Refill(f, queue, tileHits, &next, p, int(l), out);
            }
    }
}

void MarchTile(const PacketFrame &f, ROI tile, ChannelImage *out, PacketStats *stats) {
    const bool dvr = f.march->settings.mode == RenderMode::Dvr;
    switch (f.view.type) {
        case VoxelType::U8:
            return dvr ? MarchTileTyped<uint8_t, true>(f, tile, out, stats)
                       : MarchTileTyped<uint8_t, false>(f, tile, out, stats);
        case VoxelType::U16:
            return dvr ? MarchTileTyped<uint16_t, true>(f, tile, out, stats)
                       : MarchTileTyped<uint16_t, false>(f, tile, out, stats);
        case VoxelType::F32:
            return dvr ? MarchTileTyped<float, true>(f, tile, out, stats)
                       : MarchTileTyped<float, false>(f, tile, out, stats);
    }
}

void PowRow(const float *x, float e, float *out, size_t n) {
    const DF df;
    const size_t N = hn::Lanes(df);
    HWY_ALIGN float buf[kLanes];
    for (size_t i = 0; i < n; i += N) {
        const size_t m = std::min(N, n - i);
        std::fill(buf, buf + N, 1.0f);
        std::copy(x + i, x + i + m, buf);
        hn::Store(PowVec(df, hn::Load(df, buf), e), df, buf);
        std::copy(buf, buf + m, out + i);
    }
}

}  // namespace HWY_NAMESPACE
}  // namespace fluoray
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace fluoray {

HWY_EXPORT(MarchTile);
HWY_EXPORT(PowRow);

bool PacketMarchSupports(const MarchContext &ctx, const VoxelView &view, bool surfaces) {
    if (!SimdSampleSupports(view)) return false;
    if (surfaces && ctx.settings.mode != RenderMode::Dvr) return false;
    if (ctx.settings.mode == RenderMode::Dvr) return !ctx.tf.solid;
    return true;
}

void RenderTilePacket(const PacketFrame &frame, ROI tile, ChannelImage *out, PacketStats *stats) {
    HWY_DYNAMIC_DISPATCH(MarchTile)(frame, tile, out, stats);
}

ChannelImage RenderDepthGroupPacket(const std::vector<MarchContext> &contexts,
                                    const SurfaceLayer &surfaces) {
    const int n = int(contexts.size());
    if (n < 1 || n > kMaxPacketChannels) return ChannelImage{};
    const MarchContext &c0 = contexts[0];
    const bool meshes = surfaces.Active();
    std::vector<VoxelView> views(contexts.size());
    for (int ch = 0; ch < n; ++ch) {
        const MarchContext &ctx = contexts[size_t(ch)];
        const Volume &v = *ctx.volume;
        VoxelView &view = views[size_t(ch)];
        view.data = v.bytes.data(), view.type = v.type, view.size = v.size;
        view.bytes = v.bytes.size();
        view.normScale = ctx.tf.normScale, view.normBias = ctx.tf.normBias;
        view.interpolation = ctx.settings.interpolation;
        if (v.VoxelCount() == 0 || ctx.settings.mode != RenderMode::Dvr ||
            v.type != c0.volume->type || v.size != c0.volume->size ||
            !PacketMarchSupports(ctx, view, meshes))
            return ChannelImage{};
    }
    // The group's empty space: a sub-cell is empty where every channel rejects every sample.
    std::vector<float> live;
    glm::ivec3 subcells{0};
    for (int ch = 0; ch < n; ++ch) {
        const std::shared_ptr<const MacrocellGrid> grid =
            CachedMacrocellGrid(*contexts[size_t(ch)].volume, true);
        std::vector<float> vMax = ClassifySubcells(*grid, contexts[size_t(ch)].tf);
        subcells = grid->subcells;
        if (live.empty()) live.assign(vMax.size(), -kInfinity);
        for (size_t i = 0; i < vMax.size(); ++i)
            live[i] = std::max(live[i], vMax[i] == -kInfinity ? -kInfinity : 0.0f);
    }
    const std::vector<uint8_t> empty = SubcellEmptyDistance(subcells, live);

    PacketFrame frame;
    frame.march = &c0;
    frame.view = views[0];
    frame.cells = subcells;
    frame.emptyDistance = empty.data();
    frame.surfaces = meshes ? &surfaces : nullptr;
    frame.channels = n;
    frame.group = &contexts;
    for (int ch = 1; ch < n; ++ch) {
        frame.groupMarch[ch] = &contexts[size_t(ch)];
        frame.groupView[ch] = views[size_t(ch)];
    }
    const Camera &camera = c0.camera;
    ChannelImage out(camera.width, camera.height, false);
    if (c0.settings.surfaceDepth) out.surfaceDepth.assign(out.image.PixelCount(), kInfinity);
    out.depthNear = c0.depthNear;
    out.depthFar = c0.depthFar;
    out.orthographic = camera.projection == Projection::Orthographic;
    ParallelForTiles(camera.width, camera.height, kTileSize,
                     [&](ROI tile) { RenderTilePacket(frame, tile, &out, nullptr); });
    return out;
}

void PowSimdForTest(const float *x, float e, float *out, size_t n) {
    HWY_DYNAMIC_DISPATCH(PowRow)(x, e, out, n);
}

}  // namespace fluoray
#endif  // HWY_ONCE
