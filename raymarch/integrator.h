// The reference ray integrator: one ray in, one pixel's worth of results out. Pure: it
// knows no threads, tiles or images (render.h drives it). This is the readable spec in
// code; the fast marcher is tested against it.
//
// Sampling: a ray is marched in voxel-index space with a fixed step of 1/r voxels
// (r = sample rate), so the spec's opacity correction is k = Δ/Δ0 = 1/r (spec section 1
// step 6) whatever the voxel spacing. Samples sit at the middles of the steps,
// t = t0 + (j + ½)·Δt from the ray's entry t0 into the (clipped) volume box, so an
// orthographic ray along an axis at r = 1 samples exactly the voxel centres.
#pragma once

#include "core/camera.h"
#include "core/transfer_function.h"
#include "core/volume.h"
#include "raymarch/march_settings.h"
#include "raymarch/transfer_function_eval.h"

namespace fluoray {

// Everything a ray needs, set up once per channel, frame and camera.
struct MarchContext {
    const Volume *volume = nullptr;
    MarchSettings settings;
    TransferFunctionConstants tf;
    bool needGradient = false;  // boundary > 0, shading, or gradient colour mapping
    bool shading = false;
    float shadingSpecular = 10.0f;  // ns
    float shadingAmbient = 1.0f;    // a' = 2 − lowShading
    glm::vec3 spacing{1.0f}, invSpacing{1.0f};
    glm::vec3 gridSize{1.0f};
    Box worldClip;           // clip box in world units
    float stepIndex = 0.5f;  // step length in voxels (1/r)
    // The slice planes' spacing (MarchSettings::sliceSpacing/r); 0: steps of stepIndex.
    float sliceStep = 0.0f;
    float gradientScale = 1.0f;  // raw central difference → 0.5·|s|·Δx
    Camera camera;
    float depthNear = 0.0f, depthFar = 1.0f;  // eye depths of the clip box
    // The fog ramp, from fogStart to fogEnd over the depth d, or over |d − fogEye| when
    // fogFold (MarchSettings::fogEye…fogEnd); the spec's is depthNear to depthFar.
    bool fogFold = false;
    float fogEye = 0.0f, fogStart = 0.0f, fogEnd = 1.0f;
    float gradientStepZ = 1.0f;  // voxels (MarchSettings::fluorenderGradient)
};

// CentralDifference (raymarch/sampler.h) with a z step of stepZ voxels (FluoRender
// compatibility); stepZ = 1 gives the same result to the bit.
template <typename T>
glm::vec3 CentralDifference(const VoxelGrid<T> &g, glm::vec3 p, Interpolation interp, float stepZ) {
    return {Sample(g, p - glm::vec3(1, 0, 0), interp) - Sample(g, p + glm::vec3(1, 0, 0), interp),
            Sample(g, p - glm::vec3(0, 1, 0), interp) - Sample(g, p + glm::vec3(0, 1, 0), interp),
            Sample(g, p - glm::vec3(0, 0, stepZ), interp) -
                Sample(g, p + glm::vec3(0, 0, stepZ), interp)};
}

MarchContext CommitMarch(const Volume &volume, const TransferFunction &tf,
                         const MarchSettings &settings, const Camera &camera);

struct PixelResult {
    glm::vec4 rgba{0.0f};            // premultiplied
    float depth = kInfinity;         // DVR: where alpha passes 0.5; MIP: the maximum sample
    float maxValue = 0.0f;           // MIP modes: t of the brightest sample
    float attribute = 0.0f;          // MIP modes: colour-map u of that sample
    float surfaceDepth = kInfinity;  // nearest sample with t²·A ≥ 0.05
};

// `hits` (optional): mesh surfaces along this ray (raymarch/surface_hits.h), each
// composited into the integral at its depth: a hit at t is composited just before the
// first sample with t_sample > t (after the last sample if none), with its own alpha, so
// any number of transparent layers composites exactly in depth order. Hits count for
// the depth outputs like samples: depth where the accumulated alpha passes 0.5, and
// surfaceDepth at the first hit with alpha ≥ 0.05. Fog applies to hits as to samples.
// MIP modes: the samples between successive hits form segments; each segment's MIP is
// composited "over" in depth order with the hits (result = M0 over h1 over M1 over …),
// which is plain MIP without hits. Once the accumulated alpha reaches
// earlyTermination after a hit (an opaque surface), later samples are ignored, also for
// maxValue and attribute; depth is the nearer of the brightest visible sample and the
// hit where the alpha passes 0.5. With hits == nullptr (or no hits) the result is
// bit-identical to the march without meshes.
struct SurfaceHits;
PixelResult IntegrateRay(const Ray &ray, const MarchContext &ctx,
                         const SurfaceHits *hits = nullptr);

// The hit step of IntegrateRay, for marchers that place samples themselves (depth
// groups): composites hits[*next…] with t < tLimit front to back into *acc (fog,
// surfaceDepth, and *depth where the alpha passes 0.5, as described above) and advances
// *next. Returns true once acc->a reaches earlyTermination. No-op for hits == nullptr.
bool CompositeSurfaceHits(const SurfaceHits *hits, size_t *next, float tLimit,
                          const MarchContext &ctx, glm::vec4 *acc, PixelResult *out, float *depth,
                          bool *depthSet);

// [C] headlight shading factor S (spec section 2) for λ = |l·n|.
float HeadlightShading(float lambda, float ambient, float specular);

// The fog fraction at eye depth `depth` (spec section 1, [C]): fog·(1 − e^(−(2.5z)²)), z the
// depth's place in the fog ramp (MarchContext::fogFold…fogEnd); colours are scaled by
// 1 − Fog.
float Fog(const MarchContext &ctx, float depth);

}  // namespace fluoray
