#include "render/view_renderer.h"

#include <cmath>

#include "core/error.h"
#include "raymarch/render.h"

namespace fluoray {

glm::vec3 DefaultChannelColor(int channel, int count) {
    if (count <= 1) return glm::vec3(1.0f);
    static const glm::vec3 rgb[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    return channel < 3 ? rgb[channel] : glm::vec3(1.0f);
}

Image RenderView(const ViewSetup &view) {
    if (view.channels.empty()) throw Error("nothing to render: no channels");
    Image sum(view.camera.width, view.camera.height);
    for (const ChannelSetup &ch : view.channels) {
        ChannelImage ci = RenderChannel(*ch.volume, ch.tf, ch.march, view.camera);
        // Composite mode: channels are added, unclamped.
        for (size_t i = 0; i < sum.rgba.size(); ++i) sum.rgba[i] += ci.image.rgba[i];
        for (size_t i = 0; i < sum.depth.size(); ++i)
            sum.depth[i] = std::min(sum.depth[i], ci.image.depth[i]);
    }
    // View pass: c = b'·c, alpha 2a − a², blended over the background.
    Image out = sum;
    for (size_t i = 0; i < out.PixelCount(); ++i) {
        float *p = &out.rgba[i * 4];
        float a = p[3];
        float a2 = std::min(std::max(2.0f * a - a * a, 0.0f), 1.0f);
        for (int c = 0; c < 3; ++c)
            p[c] = view.viewBrightness * p[c] + (1.0f - a2) * view.background[c];
        p[3] = a2;
    }
    return out;
}

}  // namespace fluoray
