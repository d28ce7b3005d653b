// The fast ray marcher: the reference integrator's arithmetic (raymarch/integrator.h),
// sample for sample on the same grid t0 + (j + ½)·Δt, with three things added around it:
//  - empty-space skipping over a macrocell min/max grid (raymarch/empty_space.h): a run
//    of samples is skipped only where no sample in it can change the pixel, given the
//    thresholds in force (DVR) or the ray's current maximum (MIP modes);
//  - a SIMD sample-run kernel (raymarch/simd_sample.h) that computes the raw values of
//    up to 64 consecutive samples at once; compositing stays a plain scalar loop;
//  - early termination, as in the reference.
// The image is bit-identical to the reference's (tests/raymarch/fast_march_test.cpp)
// and, every pixel being computed on its own, to itself for any thread count.
//
// RenderChannel (raymarch/render.h) calls RenderChannelFast unless
// MarchSettings::reference is set or FastMarchSupports says no; other code should call
// RenderChannel. Call RenderChannelFast directly only to reuse a macrocell grid across
// frames of the same volume or to pick the scalar kernel (benchmarks, tests).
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
    uint64_t cellVisits = 0;    // macrocell look-ups
    uint64_t samplesTaken = 0;  // samples the kernel computed
    uint64_t runs = 0;          // kernel calls (packet marcher: vector steps)
    uint64_t retries = 0;       // packet MIP: rays marched again after a failed guess
};

struct FastMarchOptions {
    // A grid built by BuildMacrocellGrid from this very volume (same voxels), or null to
    // build one for this frame (one pass over the volume).
    const MacrocellGrid *grid = nullptr;
    // false: the scalar sample-run loop instead of the Highway kernel (and no packets).
    bool simd = true;
    // false: never the packet marcher (raymarch/packet_march.h), always one ray at a time.
    bool packets = true;
    // If set, filled in (costs a little; null in normal use).
    FastMarchStats *stats = nullptr;
    // Mesh surfaces composited into the integral (raymarch/surface_render.h), or null.
    // Taken by the packet marcher (DVR); otherwise the frame goes to the reference.
    const SurfaceLayer *surfaces = nullptr;
};

// False for what the fast marcher leaves to the reference: solid mode in DVR (every
// sample is opaque there, so a ray stops at its first sample and nothing is gained) and
// empty volumes.
bool FastMarchSupports(const Volume &volume, const TransferFunction &tf,
                       const MarchSettings &settings);

ChannelImage RenderChannelFast(const Volume &volume, const TransferFunction &tf,
                               const MarchSettings &settings, const Camera &camera,
                               const FastMarchOptions &options = {});

}  // namespace fluoray
