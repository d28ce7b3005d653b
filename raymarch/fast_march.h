// The fast ray marcher: the reference integrator's arithmetic (raymarch/integrator.h),
// sample for sample on the same grid t0 + (j + ½)·Δt, run by the packet marcher
// (raymarch/packet_march.h: one ray per SIMD lane, lanes refilled as rays end) with
// empty-space skipping over the macrocell grid's classification (raymarch/empty_space.h)
// and early termination, as in the reference. The image is bit-identical to the
// reference's (tests/raymarch/fast_march_test.cpp) and, every pixel being computed on its
// own, to itself for any thread count.
//
// RenderChannel (raymarch/render.h) is the one dispatch point: it calls RenderChannelFast
// when FastMarchSupports says yes and MarchSettings::reference is not set; other code
// should call RenderChannel. Call RenderChannelFast directly only to reuse a macrocell
// grid across frames of the same volume or to read its counters (benchmarks, tests).
#pragma once

#include <cstdint>

#include "core/camera.h"
#include "core/image.h"
#include "core/transfer_function.h"
#include "core/volume.h"
#include "raymarch/embree_scene.h"
#include "raymarch/empty_space.h"
#include "raymarch/integrator.h"

namespace fluoray {

// What the fast marcher did in one frame, for benchmarks (summed over tiles).
struct FastMarchStats {
    uint64_t cellVisits = 0;    // cell look-ups (lanes busy in the steps)
    uint64_t samplesTaken = 0;  // samples computed
    uint64_t runs = 0;          // vector steps
    uint64_t retries = 0;       // packet MIP: rays marched again after a failed guess
};

struct FastMarchOptions {
    // A grid built by BuildMacrocellGrid from this very volume (same voxels), or null to
    // build one for this frame (one pass over the volume).
    const MacrocellGrid *grid = nullptr;
    // If set, filled in (costs a little; null in normal use).
    FastMarchStats *stats = nullptr;
    // Mesh surfaces composited into the integral (raymarch/surface_render.h), or null.
    // Taken in DVR; in the MIP modes the frame goes to the reference.
    const SurfaceLayer *surfaces = nullptr;
};

// False for what the fast marcher leaves to the reference: solid mode in DVR (every
// sample is opaque there, so a ray stops at its first sample and nothing is gained),
// DVR with the colour map as transfer function (MarchSettings::colormapDvr), mesh
// surfaces in the MIP modes, empty volumes and volumes of more than 2^32 rows
// (raymarch/simd_sample.h; volumes of any size in bytes are taken).
bool FastMarchSupports(const Volume &volume, const TransferFunction &tf,
                       const MarchSettings &settings, bool surfaces = false);

// The frame by the packet marcher, or by the reference where FastMarchSupports says no.
ChannelImage RenderChannelFast(const Volume &volume, const TransferFunction &tf,
                               const MarchSettings &settings, const Camera &camera,
                               const FastMarchOptions &options = {});

}  // namespace fluoray
