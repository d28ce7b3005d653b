// The colour-mapped MIP 2D pass (spec section 3, the paper's section 4.3): the marcher
// kept, per pixel, the brightest sample's value t (maxValue) and colour-map attribute u
// (attribute); this pass maps u through the colour map.
//
// The [C] model renders a white MIP and colour-maps it in 2D. Our definition, with
// a = clamp(maxValue, 0, 1) and p the alpha power (1 normally, 2 with "transparent"):
//   alpha = a^p,  rgb = Colormap(ColormapRange(u, low, high)) · alpha   (premultiplied).
// So the un-premultiplied colour rgb/alpha is exactly the map's colour of the brightest
// sample's u (the hue is exact), and the intensity is carried by alpha as in a white MIP
// (whose alpha is t^p). Pixels no sample reached (maxValue ≤ 0) are (0, 0, 0, 0).
// Depth passes through from the ChannelImage's image.
// Conventions as in imagespace/tone_map.h; false also when src has no MIP data.
#pragma once

#include <glm/glm.hpp>

#include "core/colormap.h"
#include "core/image.h"

namespace fluoray {

struct ColormapMipParams {
    ColormapName colormap = ColormapName::Rainbow;
    float inverse = 1.0f;                  // inv = ±1, "colormap inverse"
    glm::vec3 color1{1.0f}, color2{0.0f};  // C1, C2 of the [H] maps
    float low = 0.0f, high = 1.0f;         // colour-map range applied to u
    float alphaPower = 1.0f;               // p
};

glm::vec4 ColormapMipPixel(float maxValue, float u, const ColormapMipParams &params);

bool ColormapMip(Image &dst, const ChannelImage &src, const ColormapMipParams &params,
                 ROI roi = {});
Image ColormapMip(const ChannelImage &src, const ColormapMipParams &params);

}  // namespace fluoray
