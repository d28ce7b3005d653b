// The machine's limit for the ray marcher's sampling: every sample of every ray of a
// frame, 16 rays per vector (one per lane), trilinear, folded into a running maximum of
// the raw value, with no skipping, no transfer function and no per-ray bookkeeping.
// The rays are set up outside the timing (SetupRay, the marchers' own sample grid). What
// the packet marcher costs above this is its own work: the macrocell look-ups and
// jumps, the curve of the samples that may be a maximum, refills, compositing.
#pragma once

#include <vector>

#include "raymarch/integrator.h"
#include "raymarch/ray_setup.h"

namespace fluoray {

// The rays of a frame that meet the volume, as planes, padded to whole vectors (padding
// rays have no samples).
struct PlainRays {
    std::vector<float> ox, oy, oz, dx, dy, dz, t0, dt;
    std::vector<int> n;
    double samples = 0.0;
};

PlainRays SetupPlainRays(const MarchContext &ctx);

// The sum of the rays' maxima (so nothing is optimised away), over rays [begin, end) of
// a u16 volume; begin and end multiples of 16.
double PlainMipU16(const Volume &volume, const PlainRays &rays, size_t begin, size_t end);

}  // namespace fluoray
