// Depth mode (spec section 6): all channels of a group sampled along the same ray at the
// same positions, each step compositing every channel's sample in list order ("over",
// first channel in front at equal depth; MAX for MIP), so the spatial order between
// channels is right. The channels must share a grid (size and spacing).
//
// Shared sampling: the group marches at the highest sample rate of its channels, and
// every channel's opacity correction uses that step (k = 1/r_max), so each channel's
// opacity per unit length is what it would be alone.
#pragma once

#include <vector>

#include "core/camera.h"
#include "core/image.h"
#include "raymarch/embree_scene.h"
#include "raymarch/integrator.h"

namespace fluoray {

struct DepthGroupChannel {
    const Volume *volume = nullptr;
    TransferFunction tf;
    MarchSettings settings;  // mode and interpolation must agree across the group
};

// Throws fluoray::Error when the channels do not share a grid or disagree in mode.
std::vector<MarchContext> CommitDepthGroup(const std::vector<DepthGroupChannel> &channels,
                                           const Camera &camera);

// `hits` (optional): mesh surfaces composited at their depths between the shared sample
// positions, exactly as IntegrateRay does for one channel (integrator.h).
PixelResult IntegrateRayDepthGroup(const Ray &ray, const std::vector<MarchContext> &contexts,
                                   const SurfaceHits *hits = nullptr);

// `surfaces` (optional): meshes traced per tile (embree_scene.h) and composited in.
ChannelImage RenderDepthGroup(const std::vector<DepthGroupChannel> &channels, const Camera &camera,
                              const SurfaceLayer &surfaces = {});

}  // namespace fluoray
