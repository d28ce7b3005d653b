// A view of one time point of a dataset: channels marched one by one, combined, then
// the view-level pass onto the background. This is the driver that hands ChannelImages
// from raymarch/ to imagespace/.
#pragma once

#include <string>
#include <vector>

#include "core/camera.h"
#include "core/dataset.h"
#include "core/image.h"
#include "core/transfer_function.h"
#include "raymarch/march_settings.h"

namespace fluoray {

struct ChannelSetup {
    const Volume *volume = nullptr;
    TransferFunction tf;
    MarchSettings march;
    std::string colormap = "rainbow";  // colour-mapped MIP only
    float colormapInverse = 1.0f;
};

struct ViewSetup {
    Camera camera;
    std::vector<ChannelSetup> channels;  // combined in composite mode (added)
    glm::vec3 background{0.0f};
    // View-level tone pass (spec section 4): FluoRender's default view brightness.
    float viewBrightness = 1.135f;
};

// FluoRender's default channel colours: one channel white; several red, green, blue,
// then white for the rest (spec section 7).
glm::vec3 DefaultChannelColor(int channel, int channelCount);

Image RenderView(const ViewSetup &view);

}  // namespace fluoray
