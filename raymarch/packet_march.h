// The packet marcher: the fast marcher's inner engine for every mode but solid DVR (DVR
// with or without shading, boundary and fog; MIP and colour-mapped MIP), one ray per SIMD lane
// (16 on AVX-512), every lane one sample per step. Lanes are refilled from the tile's
// pixel queue as their rays end, so a vector stays full however long each ray is.
//
// Exactness: each lane does the reference's arithmetic (raymarch/integrator.cpp) on the
// reference's sample grid, operation for operation — the same positions, the same
// trilinear lerps (raymarch/voxel_fetch-inl.h), the same transfer function with the same
// x^e (core/pow.h and its SIMD copy raymarch/simd_pow-inl.h), the same "over" — so the
// image is bit-identical to the reference's, for every thread count (a pixel never sees
// another lane's data). Empty space is skipped per lane by the sample's own macrocell
// (raymarch/empty_space.h): a lane whose sample lies in a cell that cannot contribute
// jumps to the last sample certainly inside the empty cube around it (DVR: the Chebyshev
// empty distance; MIP: the cell, when its bound is at most the lane's maximum, or below
// the ray's guess: MIP rays start with half the smaller maximum of two finished
// neighbours and are marched again, without a guess, if their maximum falls short).
// Mesh surfaces (DVR): each tile's rays are traced first (embree_scene.h, TraceTile), and
// a lane composites its hits with the reference's CompositeSurfaceHits just before the
// first sample past them, as IntegrateRay does.
//
// RenderChannelFast (raymarch/fast_march.h) calls this when PacketMarchSupports says yes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/image.h"
#include "core/parallel.h"
#include "raymarch/embree_scene.h"
#include "raymarch/integrator.h"
#include "raymarch/simd_sample.h"

namespace fluoray {

constexpr int kMaxPacketChannels = 8;  // channels of a depth group the packets take

// What the packet marcher reads, set up once per channel (or depth group) and frame.
struct PacketFrame {
    const MarchContext *march = nullptr;
    VoxelView view;
    // The cells the mode skips by: DVR sub-cells (MacrocellGrid::subcells), MIP cells.
    glm::ivec3 cells{0};
    // DVR: SubcellEmptyDistance per sub-cell, padded to whole 32-bit words (a gather reads
    // the word that holds a sub-cell's byte).
    const uint8_t *emptyDistance = nullptr;
    // MIP modes: MipCellBound per cell and its maximum over the grid.
    const float *tBound = nullptr;
    float tBoundMax = kInfinity;
    // Mesh surfaces composited into the integral (DVR only), or null.
    const SurfaceLayer *surfaces = nullptr;
    // A depth group (raymarch/depth_group.h; DVR only): channels 1 … channels − 1, sampled
    // at channel 0's positions (march, view above) and composited after it in list order
    // at each step. Same grid and voxel type as channel 0; emptyDistance is then that of
    // the group (a cell is empty only where every channel's is).
    int channels = 1;
    const std::vector<MarchContext> *group = nullptr;  // all of them, channel 0 first
    const MarchContext *groupMarch[kMaxPacketChannels] = {};
    VoxelView groupView[kMaxPacketChannels];
};

// What the packet marcher did (summed over a tile), for benchmarks.
struct PacketStats {
    uint64_t steps = 0;         // vector steps
    uint64_t laneSteps = 0;     // lanes busy in those steps (cell look-ups)
    uint64_t samplesTaken = 0;  // samples computed (lanes that sampled)
    uint64_t retries = 0;       // MIP rays marched again after a failed guess
};

// True for DVR but solid mode (shading, boundary extraction and fog included), with or
// without mesh surfaces (depth groups too, each channel with its own shading and boundary,
// without fog as their reference), and for MIP and
// colour-mapped MIP (any attribute) without surfaces, on volumes the SIMD kernel reads
// (simd_sample.h).
bool PacketMarchSupports(const MarchContext &ctx, const VoxelView &view, bool surfaces);

// A depth group (every channel as above, DVR, the same voxel type, at most
// kMaxPacketChannels) rendered by packets, or an empty image (no pixels) when the packets
// do not take it. The image is RenderDepthGroup's, bit for bit.
ChannelImage RenderDepthGroupPacket(const std::vector<MarchContext> &contexts,
                                    const SurfaceLayer &surfaces);

// Renders the tile's pixels of *out (layout as RenderChannel's). stats may be null.
void RenderTilePacket(const PacketFrame &frame, ROI tile, ChannelImage *out, PacketStats *stats);

// out[i] = PowF(x[i], e) (core/pow.h) by the SIMD copy, for tests.
void PowSimdForTest(const float *x, float e, float *out, size_t n);

}  // namespace fluoray
