#include "fluorender/frame.h"

#include <algorithm>
#include <cmath>

#include "core/math.h"
#include "fluorender/blend_buffer.h"
#include "fluorender/pick.h"

namespace fluoray {

FrameSetup FluoRenderFrameSetup(const Scene &scene, const Channel &first, const Volume &vol,
                                const Camera &view) {
    const FluoRenderCompat &fc = scene.fluorender;
    FrameSetup setup;
    setup.camera = view;
    Camera *camera = &setup.camera;
    setup.gradientZStep = fc.gradientZStep;
    setup.clipInset = 1e-5f;
    setup.shadowZoom = std::max(fc.scale, 1.0);
    if (fc.interactive)
        setup.sampleRateScale = 0.5f;  // irate_ = rate/2 (VolumeRenderer::set_sampling_rate)
    // Sampled where FluoRender's slices lie, in both draws: their density gives a voxel
    // 1.02 (golgi, front) to 2.03 (nuclei, z spacing 4.8 times x) times the optical depth
    // of r samples per voxel, and their phase decides how near a thin structure's peak the
    // samples fall (docs/fluorender-fidelity.md).
    setup.slices = true;
    // The displayed zoom (VRenderView::UpdateScaleFactor): scale_mode 1 and 2 divide by
    // the 1:1 zoom 2·radius/(spacing.y·height), 2 also by spacing.x.
    double shown = fc.scale;
    const double oneToOne = 2.0 * fc.radius / (vol.spacing.y * double(camera->height));
    if (fc.scaleMode >= 1 && oneToOne > 0.0) shown /= oneToOne;
    if (fc.scaleMode == 2) shown /= vol.spacing.x;
    setup.marchScale = fc.blendBuffer ? FluoRenderBlendScale(fc.scale, fc.radius, vol.spacing.y,
                                                             camera->height, fc.interactive)
                                      : 1.0;
    glm::dvec3 eye = fc.eye, pin(0.0);
    // The pick's threshold is 0.8 × the alpha FluoRender reads back at the canvas centre,
    // which was 0 in every reference render: the first voxel with any opacity is taken.
    const bool pinned = (fc.pin || (fc.autoPin && shown > 10.0)) &&
                        FluoRenderPick(vol, first.tf, first.mode != RenderMode::Dvr, first.clip,
                                       *camera, 0.0, &pin);
    // FluoRender moves the object only when that moves it by more than ten voxels.
    if (pinned && glm::length(pin - fc.origin) > 10.0 * vol.spacing.x) {
        camera->position += pin - fc.origin;
        eye += pin - fc.origin;
    }
    const float eyeDepth = camera->Depth(glm::vec3(eye));
    // The shadow's depth pass stores window depth over FluoRender's projection
    // (HandleProjection: glm::ortho(..., −farclip/100, farclip), or perspective from
    // nearclip to farclip), measured from its eye; +infinity (no sample) reads 1.
    if (fc.farClip > 0.0) {
        const bool ortho = camera->projection == Projection::Orthographic;
        setup.shadowNear = eyeDepth + float(ortho ? -fc.farClip / 100.0 : fc.nearClip);
        setup.shadowFar = eyeDepth + float(fc.farClip);
    }
    if (scene.fog <= 0.0f) return setup;
    const Box world = vol.WorldBounds();
    const glm::vec3 lo = glm::clamp(glm::min(first.clip.lo, first.clip.hi), 0.0f, 1.0f);
    const glm::vec3 hi = glm::clamp(glm::max(first.clip.lo, first.clip.hi), 0.0f, 1.0f);
    float dMin = kInfinity, dMax = -kInfinity;
    for (int c = 0; c < 8; ++c) {
        glm::vec3 f((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z);
        float d = camera->Depth(world.lo + f * world.Size()) - eyeDepth;
        dMin = std::min(dMin, d), dMax = std::max(dMax, d);
    }
    // |z| of the two extremes: with the eye inside the box's depth range the range folds.
    setup.fogRange = true;
    setup.fogEye = eyeDepth;
    setup.fogStart = std::min(std::fabs(dMin), std::fabs(dMax));
    setup.fogEnd = std::max(std::fabs(dMin), std::fabs(dMax));
    if (pinned) {
        const float p = camera->Depth(glm::vec3(pin)) - eyeDepth;
        if (p > setup.fogStart && p < setup.fogEnd) setup.fogStart = p;
    }
    return setup;
}

}  // namespace fluoray
