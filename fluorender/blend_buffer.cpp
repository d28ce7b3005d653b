#include "fluorender/blend_buffer.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/math.h"
#include "core/parallel.h"
#include "imagespace/shadow.h"

namespace fluoray {

double FluoRenderBlendScale(double scale, double radius, double spacingY, int height,
                            bool interactive) {
    if (!(scale > 0.0) || !(radius > 0.0) || !(spacingY > 0.0) || height <= 0) return 1.0;
    double oneToOne = 2.0 * radius / (spacingY * double(height));  // Get121ScaleFactor
    // 1 / zoomData, clamped as draw_volume clamps it for blend_int or blend_hi.
    double s = interactive ? std::clamp(oneToOne / scale, 0.1, 1.0)
                           : std::clamp(oneToOne / scale, 0.5, 2.0);
    return std::fabs(s - 1.0) > 0.05 ? s : 1.0;
}

int BlendBufferExtent(int n, double s) {
    return std::max(1, int(double(n) * s + 0.5));
}

namespace {

// One axis of the lookup: the two texels and the weight of the second.
struct Tap {
    int i0, i1;
    float a;
};

std::vector<Tap> Taps(int from, int to) {
    std::vector<Tap> taps(static_cast<size_t>(to));
    for (int i = 0; i < to; ++i) {
        double u = (double(i) + 0.5) * double(from) / double(to) - 0.5;
        u = std::clamp(u, 0.0, double(from - 1));
        int i0 = std::min(int(u), from - 1);
        taps[size_t(i)] = {i0, std::min(i0 + 1, from - 1), float(u - double(i0))};
    }
    return taps;
}

// Eye depth of window depth d, the inverse of WindowDepth over [0, 1); 1 reads +infinity.
float EyeDepth(float d, float n, float f, bool orthographic) {
    if (!(d < 1.0f)) return kInfinity;
    if (orthographic) return n + d * (f - n);
    return f * n / (f - d * (f - n));
}

}  // namespace

ChannelImage ResampleChannel(const ChannelImage &src, int width, int height) {
    const int w = src.image.width, h = src.image.height;
    if (w == width && h == height) return src;
    ChannelImage dst(width, height, src.HasMipData());
    dst.depthNear = src.depthNear, dst.depthFar = src.depthFar;
    dst.orthographic = src.orthographic;
    const bool surface = !src.surfaceDepth.empty();
    std::vector<float> window;
    if (surface) {
        window.resize(src.surfaceDepth.size());
        for (size_t i = 0; i < window.size(); ++i)
            window[i] =
                WindowDepth(src.surfaceDepth[i], src.depthNear, src.depthFar, src.orthographic);
        dst.surfaceDepth.assign(dst.image.PixelCount(), kInfinity);
    }
    const std::vector<Tap> tx = Taps(w, width), ty = Taps(h, height);
    ParallelFor(height, [&](int64_t row) {
        const int y = int(row);
        const Tap &r = ty[size_t(y)];
        const size_t row0 = size_t(r.i0) * size_t(w), row1 = size_t(r.i1) * size_t(w);
        for (int x = 0; x < width; ++x) {
            const Tap &c = tx[size_t(x)];
            const size_t s[4] = {row0 + size_t(c.i0), row0 + size_t(c.i1), row1 + size_t(c.i0),
                                 row1 + size_t(c.i1)};
            const float wt[4] = {(1.0f - c.a) * (1.0f - r.a), c.a * (1.0f - r.a),
                                 (1.0f - c.a) * r.a, c.a * r.a};
            auto lerp = [&](const std::vector<float> &v, size_t stride, size_t k) {
                return wt[0] * v[s[0] * stride + k] + wt[1] * v[s[1] * stride + k] +
                       wt[2] * v[s[2] * stride + k] + wt[3] * v[s[3] * stride + k];
            };
            const size_t o = dst.image.Index(x, y);
            for (size_t k = 0; k < 4; ++k) dst.image.rgba[o * 4 + k] = lerp(src.image.rgba, 4, k);
            if (src.HasMipData()) {
                dst.maxValue[o] = lerp(src.maxValue, 1, 0);
                dst.attribute[o] = lerp(src.attribute, 1, 0);
            }
            if (surface)
                dst.surfaceDepth[o] =
                    EyeDepth(lerp(window, 1, 0), src.depthNear, src.depthFar, src.orthographic);
            float z = 0.0f, sum = 0.0f;
            for (int t = 0; t < 4; ++t) {
                float v = src.image.depth[s[t]];
                if (wt[t] > 0.0f && v < kInfinity) z += wt[t] * v, sum += wt[t];
            }
            dst.image.depth[o] = sum > 0.0f ? z / sum : kInfinity;
        }
    });
    return dst;
}

}  // namespace fluoray
