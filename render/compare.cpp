#include "render/compare.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"

namespace fluoray {

namespace {

constexpr int kWindow = 11;
constexpr double kSigma = 1.5;

void CheckSizes(const Image &a, const Image &b) {
    if (a.width != b.width || a.height != b.height)
        throw Error("compare: image sizes differ (" + std::to_string(a.width) + "x" +
                    std::to_string(a.height) + " and " + std::to_string(b.width) + "x" +
                    std::to_string(b.height) + ")");
}

float Quantize8(float v) {
    v = std::clamp(v, 0.0f, 1.0f);  // NaN → 0 below
    return v == v ? std::round(v * 255.0f) : 0.0f;
}

float Luma(float r, float g, float b) {
    return 0.299f * r + 0.587f * g + 0.114f * b;
}

// The 8-bit planes R, G, B and luma of a region.
struct Planes {
    int width = 0, height = 0;
    std::vector<float> c[4];  // R, G, B, luma
};

Planes Extract(const Image &img, ROI roi) {
    Planes p;
    p.width = roi.Width(), p.height = roi.Height();
    for (auto &v : p.c) v.resize(size_t(p.width) * p.height);
    for (int y = 0; y < p.height; ++y)
        for (int x = 0; x < p.width; ++x) {
            const float *s = &img.rgba[img.Index(roi.x0 + x, roi.y0 + y) * 4];
            size_t i = size_t(y) * p.width + x;
            float r = Quantize8(s[0]), g = Quantize8(s[1]), b = Quantize8(s[2]);
            p.c[0][i] = r, p.c[1][i] = g, p.c[2][i] = b, p.c[3][i] = Luma(r, g, b);
        }
    return p;
}

// Separable Gaussian "valid" filtering of a plane: out is (w − n + 1) × (h − n + 1).
std::vector<double> FilterValid(const std::vector<double> &in, int w, int h,
                                const std::vector<double> &k) {
    const int n = int(k.size());
    const int ow = w - n + 1, oh = h - n + 1;
    std::vector<double> rows(size_t(ow) * h), out(size_t(ow) * oh);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < ow; ++x) {
            double s = 0.0;
            for (int i = 0; i < n; ++i) s += k[i] * in[size_t(y) * w + x + i];
            rows[size_t(y) * ow + x] = s;
        }
    for (int y = 0; y < oh; ++y)
        for (int x = 0; x < ow; ++x) {
            double s = 0.0;
            for (int i = 0; i < n; ++i) s += k[i] * rows[size_t(y + i) * ow + x];
            out[size_t(y) * ow + x] = s;
        }
    return out;
}

std::vector<double> GaussianKernel(int n) {
    std::vector<double> k(n);
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
        double d = i - (n - 1) / 2.0;
        k[i] = std::exp(-d * d / (2.0 * kSigma * kSigma));
        sum += k[i];
    }
    for (double &v : k) v /= sum;
    return k;
}

}  // namespace

double Ssim(const float *a, const float *b, int width, int height) {
    if (width <= 0 || height <= 0) return 1.0;
    const double c1 = (0.01 * 255.0) * (0.01 * 255.0);
    const double c2 = (0.03 * 255.0) * (0.03 * 255.0);
    // A region smaller than the window is one window: the Gaussian cropped to it.
    const int nx = std::min(kWindow, width), ny = std::min(kWindow, height);
    if (nx < kWindow || ny < kWindow) {
        std::vector<double> kx = GaussianKernel(nx), ky = GaussianKernel(ny);
        double ma = 0, mb = 0, saa = 0, sbb = 0, sab = 0;
        for (int y = 0; y < ny; ++y)
            for (int x = 0; x < nx; ++x) {
                double w = kx[x] * ky[y], va = a[size_t(y) * width + x],
                       vb = b[size_t(y) * width + x];
                ma += w * va, mb += w * vb, saa += w * va * va, sbb += w * vb * vb,
                    sab += w * va * vb;
            }
        double va = saa - ma * ma, vb = sbb - mb * mb, cov = sab - ma * mb;
        return ((2 * ma * mb + c1) * (2 * cov + c2)) / ((ma * ma + mb * mb + c1) * (va + vb + c2));
    }
    const size_t n = size_t(width) * height;
    std::vector<double> pa(n), pb(n), paa(n), pbb(n), pab(n);
    for (size_t i = 0; i < n; ++i) {
        pa[i] = a[i], pb[i] = b[i];
        paa[i] = pa[i] * pa[i], pbb[i] = pb[i] * pb[i], pab[i] = pa[i] * pb[i];
    }
    std::vector<double> k = GaussianKernel(kWindow);
    std::vector<double> ma = FilterValid(pa, width, height, k),
                        mb = FilterValid(pb, width, height, k),
                        saa = FilterValid(paa, width, height, k),
                        sbb = FilterValid(pbb, width, height, k),
                        sab = FilterValid(pab, width, height, k);
    double sum = 0.0;
    for (size_t i = 0; i < ma.size(); ++i) {
        double va = saa[i] - ma[i] * ma[i], vb = sbb[i] - mb[i] * mb[i],
               cov = sab[i] - ma[i] * mb[i];
        sum += ((2 * ma[i] * mb[i] + c1) * (2 * cov + c2)) /
               ((ma[i] * ma[i] + mb[i] * mb[i] + c1) * (va + vb + c2));
    }
    return sum / double(ma.size());
}

ROI LitRegion(const Image &render, const Image &reference, float threshold, int padding) {
    CheckSizes(render, reference);
    int x0 = render.width, x1 = -1, y0 = render.height, y1 = -1;
    const float limit = threshold * 255.0f;
    for (int y = 0; y < render.height; ++y)
        for (int x = 0; x < render.width; ++x) {
            bool lit = false;
            for (const Image *img : {&render, &reference}) {
                const float *s = &img->rgba[img->Index(x, y) * 4];
                if (Luma(Quantize8(s[0]), Quantize8(s[1]), Quantize8(s[2])) > limit) lit = true;
            }
            if (!lit) continue;
            x0 = std::min(x0, x), x1 = std::max(x1, x);
            y0 = std::min(y0, y), y1 = std::max(y1, y);
        }
    if (x1 < 0) return ROI{};
    return ROI{std::max(0, x0 - padding), std::min(render.width, x1 + 1 + padding),
               std::max(0, y0 - padding), std::min(render.height, y1 + 1 + padding)};
}

ImageMetrics CompareRegion(const Image &render, const Image &reference, ROI roi) {
    CheckSizes(render, reference);
    if (roi.All()) roi = render.Full();
    Planes a = Extract(render, roi), b = Extract(reference, roi);
    ImageMetrics m;
    // 1. SSIM on luma and per channel.
    m.ssim = Ssim(a.c[3].data(), b.c[3].data(), a.width, a.height);
    double rgb = 0.0;
    for (int c = 0; c < 3; ++c) rgb += Ssim(a.c[c].data(), b.c[c].data(), a.width, a.height);
    m.ssimRgb = rgb / 3.0;
    // 2. Errors over every RGB component.
    std::vector<float> absDiff;
    absDiff.reserve(a.c[0].size() * 3);
    double se = 0.0, refSq = 0.0;
    for (int c = 0; c < 3; ++c)
        for (size_t i = 0; i < a.c[c].size(); ++i) {
            double d = double(a.c[c][i]) - b.c[c][i];
            se += d * d;
            refSq += double(b.c[c][i]) * b.c[c][i];
            absDiff.push_back(float(std::fabs(d)));
        }
    double count = double(absDiff.size());
    double mse = count > 0 ? se / count : 0.0;
    m.psnr = mse > 0.0 ? 10.0 * std::log10(255.0 * 255.0 / mse) : INFINITY;
    m.nrmse = se == 0.0 ? 0.0 : refSq > 0.0 ? std::sqrt(se / refSq) : INFINITY;
    if (!absDiff.empty()) {
        // Nearest-rank percentile: the smallest value with at least 99% at or below it.
        size_t rank = size_t(std::ceil(0.99 * count));
        rank = std::clamp<size_t>(rank, 1, absDiff.size()) - 1;
        std::nth_element(absDiff.begin(), absDiff.begin() + rank, absDiff.end());
        m.p99 = absDiff[rank];
    }
    return m;
}

Comparison CompareImages(const Image &render, const Image &reference) {
    Comparison c;
    c.whole = CompareRegion(render, reference);
    c.litRegion = LitRegion(render, reference);
    c.lit = c.litRegion.All() ? c.whole : CompareRegion(render, reference, c.litRegion);
    return c;
}

Image DifferenceImage(const Image &render, const Image &reference, float gain) {
    CheckSizes(render, reference);
    Image out(render.width, render.height);
    for (size_t i = 0; i < render.PixelCount(); ++i) {
        const float *a = &render.rgba[i * 4], *b = &reference.rgba[i * 4];
        float la = Luma(Quantize8(a[0]), Quantize8(a[1]), Quantize8(a[2])) / 255.0f;
        float lb = Luma(Quantize8(b[0]), Quantize8(b[1]), Quantize8(b[2])) / 255.0f;
        float *o = &out.rgba[i * 4];
        o[0] = std::min(1.0f, std::max(0.0f, la - lb) * gain);
        o[1] = std::min(1.0f, std::max(0.0f, lb - la) * gain);
        o[2] = 0.25f * lb;
        o[3] = 1.0f;
    }
    return out;
}

}  // namespace fluoray
