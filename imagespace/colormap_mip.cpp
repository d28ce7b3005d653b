#include "imagespace/colormap_mip.h"

#include <cmath>
#include <cstring>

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

// Pixel over a row for alpha power 1 with the map fixed at compile time, so the switch
// folds away and the loop has no branch: every pixel computes the map's colour and the
// pixels with a ≤ 0 (or NaN) select 0 afterwards. The same float operations as Pixel, so
// the same bits. The attribute u of an unreached pixel may be anything: its colour is
// computed and discarded. Cloned per vector width; every clone does the same IEEE float
// operations (no contraction: -ffp-contract=off), so results do not depend on the machine.
template <ColormapName kName>
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
__attribute__((target_clones("avx512f", "avx2", "default")))
#endif
void MipRowLinear(float *d, const float *maxValue, const float *attribute, int n,
                  const ColormapMipParams &params) {
    const float inv = params.inverse, lo = params.low, hi = params.high;
    const glm::vec3 c1 = params.color1, c2 = params.color2;
    for (int x = 0; x < n; ++x) {
        const float a = Saturate(maxValue[x]);
        const glm::vec3 c = Colormap(kName, ColormapRange(attribute[x], lo, hi), inv, c1, c2);
        const bool reached = a > 0.0f;
        d[size_t(x) * 4 + 0] = reached ? c.r * a : 0.0f;
        d[size_t(x) * 4 + 1] = reached ? c.g * a : 0.0f;
        d[size_t(x) * 4 + 2] = reached ? c.b * a : 0.0f;
        d[size_t(x) * 4 + 3] = reached ? a : 0.0f;
    }
}

using MipRowFn = void (*)(float *, const float *, const float *, int, const ColormapMipParams &);
MipRowFn MipRowFor(ColormapName name) {
    switch (name) {
        case ColormapName::Rainbow:
            return MipRowLinear<ColormapName::Rainbow>;
        case ColormapName::Hot:
            return MipRowLinear<ColormapName::Hot>;
        case ColormapName::Cool:
            return MipRowLinear<ColormapName::Cool>;
        case ColormapName::Diverging:
            return MipRowLinear<ColormapName::Diverging>;
        case ColormapName::Monochrome:
            return MipRowLinear<ColormapName::Monochrome>;
        case ColormapName::PrimarySecondary:
            return MipRowLinear<ColormapName::PrimarySecondary>;
        case ColormapName::HighKey:
            return MipRowLinear<ColormapName::HighKey>;
        case ColormapName::LowKey:
            return MipRowLinear<ColormapName::LowKey>;
        case ColormapName::IncreasedTransparency:
            return MipRowLinear<ColormapName::IncreasedTransparency>;
    }
    return nullptr;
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
    const MipRowFn row = params.alphaPower == 1.0f ? MipRowFor(params.colormap) : nullptr;
    imagespace::ParallelRows(r, [&](int y) {
        const size_t i0 = img.Index(r.x0, y);
        if (row) {
            row(&dst.rgba[i0 * 4], &src.maxValue[i0], &src.attribute[i0], r.Width(), params);
        } else {
            for (int x = r.x0; x < r.x1; ++x) {
                size_t i = img.Index(x, y);
                dst.SetPixel(x, y, Pixel(src.maxValue[i], src.attribute[i], params));
            }
        }
        if (&dst != &img)
            std::memcpy(&dst.depth[i0], &img.depth[i0], sizeof(float) * size_t(r.Width()));
    });
    return true;
}

Image ColormapMip(const ChannelImage &src, const ColormapMipParams &params) {
    Image dst;
    if (!ColormapMip(dst, src, params)) throw Error("ColormapMip: image without MIP data");
    return dst;
}

}  // namespace fluoray
