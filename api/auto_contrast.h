// Auto-contrast: a transfer function's window fitted to the data, as Fiji's "Auto"
// contrast and napari's contrast limits fit theirs, so a stack whose values fill a small
// part of its type's range (a 16-bit channel whose header states 65535 for data that
// reach 7480) does not render nearly black at FluoRender's defaults.
//
// The rule, in the spec's units (../shared/spec/fluorender-math.md sections 1 and 7):
// a sample's scaled value is v = s·x, with x the normalised raw value and s the scalar
// scale (65535/max for u16), so v runs over [0, 1] as the raw value runs over the
// type's range (u8: 0–255; u16: 0 to the channel's max value; f32: its value range).
// Over the histogram of v (kHistogramBins bins on [0, 1], every voxel of the volume)
// the window is [vLow, vHigh]: the `percent` and 100 − `percent` percentiles (percent
// 0.35 by default, Fiji's saturated share). The transfer function then takes
//   low    = vLow                       values under the window are not drawn
//   offset = max(vHigh, 1e-4)           t = clamp(v/offset)^e reaches 1 at the window top
// and keeps high, gamma3d and the rest: values above the window saturate rather than
// vanish (the high threshold rejects, it does not saturate). Counting is in integers
// over a fixed bin layout, so the result is the same for any thread count.
#pragma once

#include <cstdint>
#include <vector>

#include "core/scene.h"
#include "core/transfer_function.h"
#include "core/volume.h"
#include "render/scene_renderer.h"

namespace fluoray {

constexpr int kHistogramBins = 4096;
constexpr double kDefaultAutoContrastPercent = 0.35;

// Counts of v (see above) in kHistogramBins equal bins over [0, 1]; v outside [0, 1]
// (inverted or out-of-range f32 data) counts in the end bins.
std::vector<uint64_t> ScaledValueHistogram(const Volume &volume);

struct ContrastWindow {
    float low = 0.0f, high = 1.0f;  // vLow, vHigh
};

// The window of a histogram: the lower edge of the bin holding the `percent` percentile
// and the upper edge of the bin holding the 100 − `percent` percentile. `percent` in
// [0, 50); an empty histogram gives [0, 1].
ContrastWindow PercentileWindow(const std::vector<uint64_t> &histogram, double percent);

// low and offset from a window, as above.
void ApplyContrastWindow(const ContrastWindow &window, TransferFunction *tf);

// The same histogram of a volume read from `source` in z slabs of at most `slabBytes`
// (one plane at least), `header` carrying the volume's value range (MeasureRange): the
// out-of-core path's, equal to the whole volume's.
std::vector<uint64_t> ScaledValueHistogram(const BrickSource &source, const VolumeHeader &header,
                                           uint64_t slabBytes);

// Every channel of a scene (at its time point) fitted as above. Throws fluoray::Error
// from the provider when a volume cannot be read, or for percent outside [0, 50). A
// volume over `memoryBudgetBytes` (> 0) with a brick source (VolumeProvider::Bricks) is
// counted in slabs of a quarter of the budget, never loaded whole.
void AutoContrast(Scene &scene, VolumeProvider &volumes,
                  double percent = kDefaultAutoContrastPercent, uint64_t memoryBudgetBytes = 0);

}  // namespace fluoray
