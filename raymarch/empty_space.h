// Empty-space skipping for the fast marcher: a macrocell grid of raw min/max values,
// built once per volume, and its classification against a transfer function, per frame.
//
// Conventions, stated once:
// - Cell c on an axis of n voxels owns the sample positions whose base voxel (the i of
//   ClampAxis in raymarch/sampler.h, after clamping to the grid) lies in [c·B, (c+1)·B).
//   Its range covers voxels [c·B, min((c+1)·B, n − 1)]: the one-voxel apron on the high
//   side is the reach of trilinear and nearest interpolation, so every sample a cell owns
//   is an interpolation of values inside its range.
// - In index space the first cell extends to −∞ and the last to +∞ (clamping sends every
//   position beyond the grid to the edge voxels).
// - A cell's bound is vMax: the largest scaled value v (spec section 1 step 1) any of its
//   samples can have, or −∞ when no value in the range can pass the thresholds (step 2).
//   "Can" is conservative: the range is widened by a few float ulps, because a float
//   lerp of equal values may round one ulp above them.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "core/pow.h"
#include "core/volume.h"
#include "raymarch/transfer_function_eval.h"

namespace fluoray {

constexpr int kMacrocellShift = 3;
constexpr int kMacrocellSize = 1 << kMacrocellShift;  // B; 8³: MIP was 5% slower with 4³
// The packet marcher's DVR skips by sub-cells of B/2 (4³; measured 7% faster than by
// cells, while MIP, which compares cell bounds, is 5% slower with them): each cell split in
// two along each axis, sub-cell s owning the base voxels [s·B/2, (s + 1)·B/2) with the
// same one-voxel apron and the same infinite first and last ones. Cell c's sub-cells are
// 2c and 2c + 1 per axis (the last cell may have only the first).
constexpr int kSubcellShift = kMacrocellShift - 1;
constexpr int kSubcellSize = 1 << kSubcellShift;

// Raw (min, max) of a sub-cell of a u8 or u16 volume.
struct SubcellRange {
    uint16_t lo, hi;
};

struct MacrocellGrid {
    glm::ivec3 volumeSize{0};
    glm::ivec3 cells{0};
    std::vector<glm::vec2> range;  // raw (min, max) per cell, x fastest
    // Per sub-cell, x fastest, for u8 and u16 volumes (2 MB for 512×512×128 u16: a
    // thirty-second of the voxels' bytes); empty for f32 volumes, whose live cells are live
    // throughout.
    glm::ivec3 subcells{0};
    std::vector<SubcellRange> subRange;

    size_t Index(int cx, int cy, int cz) const {
        return size_t(cx) + size_t(cells.x) * (size_t(cy) + size_t(cells.y) * size_t(cz));
    }
    size_t SubIndex(int sx, int sy, int sz) const {
        return size_t(sx) + size_t(subcells.x) * (size_t(sy) + size_t(subcells.y) * size_t(sz));
    }
    size_t Bytes() const {
        return range.size() * sizeof(glm::vec2) + subRange.size() * sizeof(SubcellRange);
    }
};

// Cells on an axis of n voxels: every base voxel i in [0, max(n − 2, 0)] has one.
inline int MacrocellCount(int n) {
    return (n > 1 ? n - 2 : 0) / kMacrocellSize + 1;
}
inline int SubcellCount(int n) {
    return (n > 1 ? n - 2 : 0) / kSubcellSize + 1;
}

// One streaming pass over the voxels, parallel over rows of cells (of sub-cells, when
// `subcells` asks for their ranges too: DVR reads them, MIP does not).
MacrocellGrid BuildMacrocellGrid(const Volume &volume, bool subcells = true);

// The scaled value v = s·x (or 1 − s·x inverted) of a raw value, with the exact float
// operations of the reference marcher, so it is monotone in the raw value in the same way.
inline float ScaledValue(const TransferFunctionConstants &tf, float raw) {
    float x = raw * tf.normScale + tf.normBias;
    return tf.invert ? 1.0f - tf.s * x : tf.s * x;
}

// True when no v in [vLo, vHi] passes the thresholds (step 2 of spec section 1).
inline bool AllRejected(const TransferFunctionConstants &tf, float vLo, float vHi) {
    return vHi < tf.lo - tf.w || (tf.hi < 1.0f && vLo > tf.hi + tf.w);
}

// vMax per cell for this transfer function (see the conventions above). Cheap: one pass
// over the cells, a few operations each.
std::vector<float> ClassifyMacrocells(const MacrocellGrid &grid,
                                      const TransferFunctionConstants &tf);

// The coarse level of DVR skipping: per cell, the Chebyshev distance in cells to the
// nearest live cell (vMax > −∞), 0 for a live cell, capped at kMaxEmptyDistance. A cell
// at distance k is the centre of an empty cube of (2k − 1)³ cells, which a ray may cross
// in one step. One pass per axis over the cells (separable: the L∞ distance is a max of
// per-axis offsets). The vector is padded to a multiple of 4 bytes with empty cells (K),
// so that a 32-bit gather can read the byte of any cell.
constexpr int kMaxEmptyDistance = 8;
std::vector<uint8_t> EmptyDistance(const MacrocellGrid &grid, const std::vector<float> &vMax);

// vMax per sub-cell (x fastest), as ClassifyMacrocells per cell. A grid without sub-cell
// ranges (f32) gives each sub-cell its cell's vMax.
std::vector<float> ClassifySubcells(const MacrocellGrid &grid, const TransferFunctionConstants &tf);

// EmptyDistance over the sub-cells (`subcells` of them per axis), in sub-cells: the packet
// marcher's DVR skipping.
std::vector<uint8_t> SubcellEmptyDistance(glm::ivec3 subcells, const std::vector<float> &vMax);

// MIP modes: per cell, an upper bound on the curve value t (spec section 1 step 5) of any
// sample the cell owns, −∞ where every sample is rejected: t(vMax) raised by the
// relative kPowMonotoneMargin (core/pow.h: x^e in float is monotone only up to that) and
// capped at the largest t there is (MipCurveMaximum). +∞ everywhere when the bound does
// not hold (soft ramp, boundary or offset ≤ 0: then v does not bound t).
std::vector<float> MipCellBound(const std::vector<float> &vMax,
                                const TransferFunctionConstants &tf);

// The largest t = clamp(v/m, ε, u)^e of any v: PowF's maximum over the floats in
// [u·(1 − kPowMonotoneMargin), u] (below those, PowF stays under PowF(u)). About a
// thousand PowF calls.
float MipCurveMaximum(const TransferFunctionConstants &tf);

// MIP modes: a sample with scaled value v ≤ MipSkipBelow(vBest), vBest that of the ray's
// brightest sample so far, can change neither the maximum nor the maximum colour (t is
// monotone in v up to the margin of core/pow.h). Valid when MipCellBound's conditions hold.
inline float MipSkipBelow(float vBest) {
    return vBest - std::fabs(vBest) * kPowMonotoneMargin;
}

}  // namespace fluoray
