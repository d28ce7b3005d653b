#include "imagespace/colormap_mip.h"

#include <cmath>

#include "core/error.h"
#include "imagespace/image_op.h"

namespace fluoray {

namespace {

// The pixel function, internal so the row loop can inline it: with -fPIC (the libraries
// are position independent) GCC does not inline an exported function into its own TU
// (it could be interposed), and the call per pixel made ColormapMip 3× slower.
inline glm::vec4 Pixel(float maxValue, float u, const ColormapMipParams &params) {
    const float a = Saturate(maxValue);
    if (!(a > 0.0f)) return glm::vec4(0.0f);
    const float alpha = params.alphaPower == 1.0f ? a : std::pow(a, params.alphaPower);
    glm::vec3 c = Colormap(params.colormap, ColormapRange(u, params.low, params.high),
                           params.inverse, params.color1, params.color2);
    return glm::vec4(c * alpha, alpha);
}

}  // namespace

glm::vec4 ColormapMipPixel(float maxValue, float u, const ColormapMipParams &params) {
    return Pixel(maxValue, u, params);
}

bool ColormapMip(Image &dst, const ChannelImage &src, const ColormapMipParams &params, ROI roi) {
    const Image &img = src.image;
    if (!imagespace::WellFormed(img) || !src.HasMipData() ||
        src.maxValue.size() != img.PixelCount() || src.attribute.size() != img.PixelCount())
        return false;
    imagespace::PrepareDst(dst, img);
    const ROI r = imagespace::ClipRoi(roi, img.width, img.height);
    imagespace::ParallelRows(r, [&](int y) {
        for (int x = r.x0; x < r.x1; ++x) {
            size_t i = img.Index(x, y);
            dst.SetPixel(x, y, Pixel(src.maxValue[i], src.attribute[i], params));
            dst.depth[i] = img.depth[i];
        }
    });
    return true;
}

Image ColormapMip(const ChannelImage &src, const ColormapMipParams &params) {
    Image dst;
    if (!ColormapMip(dst, src, params)) throw Error("ColormapMip: image without MIP data");
    return dst;
}

}  // namespace fluoray
