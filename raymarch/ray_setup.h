// A ray's march in index space, set up once per ray: the sample grid every marcher
// (reference, fast, packet) walks, so that their samples sit at the same positions to the
// last bit. See integrator.h for the conventions (step 1/r voxels, samples at the middles
// of the steps from the ray's entry into the clip box).
#pragma once

#include <cmath>

#include <glm/glm.hpp>

#include "core/box.h"
#include "core/ray.h"
#include "raymarch/integrator.h"

namespace fluoray {

struct RaySetup {
    bool hit = false;
    float t0 = 0.0f, dt = 0.0f;
    int samples = 0;
    glm::vec3 oIndex{0.0f}, dIndex{0.0f};
    float depth0 = 0.0f, depthPerT = 0.0f;  // eye depth = depth0 + t·depthPerT
};

inline RaySetup SetupRay(const Ray &ray, const MarchContext &ctx) {
    RaySetup r;
    float t0, t1;
    if (!IntersectBox(ray, ctx.worldClip, &t0, &t1)) return r;
    // Index space: p = world/spacing − ½ puts voxel centres on integers.
    r.oIndex = ray.o * ctx.invSpacing - 0.5f;
    r.dIndex = ray.d * ctx.invSpacing;
    float lenIndex = glm::length(r.dIndex);
    if (!(lenIndex > 0.0f)) return r;
    r.dt = ctx.stepIndex / lenIndex;
    r.t0 = t0;
    const glm::vec3 &n = ctx.settings.sliceNormal;
    const float along = glm::dot(ray.d, n);
    if (ctx.sliceStep > 0.0f && along > 1e-6f) {
        // The first slice plane at or past the entry: plane k is at dot(x, n) = far − k·step,
        // k counted from the far corner toward the eye.
        // In double: the eye may be far from the volume against the slices' spacing.
        const double s0 = glm::dot(glm::dvec3(ray.o), glm::dvec3(n));
        const double far = ctx.settings.sliceFar, step = ctx.sliceStep;
        const double k = std::floor((far - (s0 + double(t0) * along)) / step);
        const double first = (far - k * step - s0) / along;
        r.dt = float(step / along);
        r.t0 = float(first - 0.5 * step / along);
    }
    // Sample j sits at t0 + (j + ½)·dt and must lie before t1.
    r.samples = int(std::ceil((t1 - r.t0) / r.dt - 0.5f));
    r.hit = r.samples > 0;
    r.depth0 = ctx.camera.Depth(ray.o);
    r.depthPerT = float(glm::dot(glm::dvec3(ray.d), ctx.camera.forward));
    return r;
}

// The t of sample j.
inline float SampleT(const RaySetup &r, int j) {
    return r.t0 + (float(j) + 0.5f) * r.dt;
}

}  // namespace fluoray
