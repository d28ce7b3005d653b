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
    Box worldClip;               // clip box in world units
    float stepIndex = 0.5f;      // step length in voxels (1/r)
    float gradientScale = 1.0f;  // raw central difference → 0.5·|s|·Δx
    Camera camera;
    float depthNear = 0.0f, depthFar = 1.0f;  // eye depths of the clip box
};

MarchContext CommitMarch(const Volume &volume, const TransferFunction &tf,
                         const MarchSettings &settings, const Camera &camera);

struct PixelResult {
    glm::vec4 rgba{0.0f};            // premultiplied
    float depth = kInfinity;         // DVR: where alpha passes 0.5; MIP: the maximum sample
    float maxValue = 0.0f;           // MIP modes: t of the brightest sample
    float attribute = 0.0f;          // MIP modes: colour-map u of that sample
    float surfaceDepth = kInfinity;  // nearest sample with t²·A ≥ 0.05
};

PixelResult IntegrateRay(const Ray &ray, const MarchContext &ctx);

// [C] headlight shading factor S (spec section 2) for λ = |l·n|.
float HeadlightShading(float lambda, float ambient, float specular);

}  // namespace fluoray
