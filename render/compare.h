// Comparing a render with a reference image (FluoRender's own, or a golden image).
//
// Conventions, stated once:
// - Both images are first quantised to 8 bits per RGB component the way an 8-bit PNG
//   stores them (clamp to [0, 1], round(255·v)); every figure is on those 8-bit values.
//   Alpha is ignored (the images compared are displayed colour).
// - Luma is Rec. 601: 0.299 R + 0.587 G + 0.114 B.
// - SSIM is Wang et al.'s, with an 11 × 11 Gaussian window (σ = 1.5), C1 = (0.01·255)²,
//   C2 = (0.03·255)², averaged over the windows that lie wholly inside the region
//   (MATLAB's "valid"); a region smaller than the window is treated as one window over
//   the whole region. `ssim` is on luma; `ssimRgb` the mean of the R, G and B SSIMs.
// - NRMSE is ‖render − reference‖ / ‖reference‖ over the RGB components of the region
//   (0 when both are zero; infinity when only the reference is zero).
// - p99 is the 99th percentile of |render − reference| over the RGB components.
// - The lit region is the bounding box of pixels whose luma exceeds 4/255 in either
//   image, padded by 8 pixels and clipped to the image; empty when no pixel is lit.
// Functions throw fluoray::Error when the sizes differ.
#pragma once

#include "core/image.h"

namespace fluoray {

struct ImageMetrics {
    double ssim = 1.0;     // on luma
    double ssimRgb = 1.0;  // mean of the per-channel SSIMs
    double psnr = 0.0;     // dB; infinity for identical regions
    double nrmse = 0.0;
    double p99 = 0.0;  // 8-bit units
};

struct Comparison {
    ImageMetrics whole;
    ImageMetrics lit;
    ROI litRegion;  // empty (All()) when nothing is lit; `lit` then equals `whole`
};

constexpr float kLitThreshold = 4.0f / 255.0f;
constexpr int kLitPadding = 8;

ROI LitRegion(const Image &render, const Image &reference, float threshold = kLitThreshold,
              int padding = kLitPadding);

// Metrics on `roi` (the default ROI means the whole image).
ImageMetrics CompareRegion(const Image &render, const Image &reference, ROI roi = {});

Comparison CompareImages(const Image &render, const Image &reference);

// A picture of where they differ: red where the render is brighter (luma), green where the
// reference is, each times `gain`; blue carries a quarter of the reference's luma so the
// structure stays visible. Alpha 1.
Image DifferenceImage(const Image &render, const Image &reference, float gain = 4.0f);

// SSIM of two 8-bit planes (values 0–255 as floats), width × height, as described above.
double Ssim(const float *a, const float *b, int width, int height);

}  // namespace fluoray
