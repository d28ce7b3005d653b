#include "api/auto_contrast.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace fluoray {

namespace {

template <typename T>
void Count(const T *data, size_t n, float scale, float bias, float s, uint64_t *bins) {
    for (size_t i = 0; i < n; ++i) {
        float v = s * (float(data[i]) * scale + bias);
        int b = v > 0.0f ? int(v * float(kHistogramBins)) : 0;  // NaN → 0
        ++bins[std::min(b, kHistogramBins - 1)];
    }
}

}  // namespace

namespace {

void CountInto(const Volume &volume, const Volume &normalized, uint64_t *bins) {
    const ValueNormalization norm = Normalization(normalized);
    const float s = ScalarScale(normalized);
    const size_t n = volume.VoxelCount();
    switch (volume.type) {
        case VoxelType::U8:
            Count(volume.Data<uint8_t>(), n, norm.scale, norm.bias, s, bins);
            break;
        case VoxelType::U16:
            Count(volume.Data<uint16_t>(), n, norm.scale, norm.bias, s, bins);
            break;
        case VoxelType::F32:
            Count(volume.Data<float>(), n, norm.scale, norm.bias, s, bins);
            break;
    }
}

}  // namespace

std::vector<uint64_t> ScaledValueHistogram(const Volume &volume) {
    std::vector<uint64_t> bins(kHistogramBins, 0);
    CountInto(volume, volume, bins.data());
    return bins;
}

std::vector<uint64_t> ScaledValueHistogram(const BrickSource &source, const VolumeHeader &header,
                                           uint64_t slabBytes) {
    std::vector<uint64_t> bins(kHistogramBins, 0);
    const Volume normalized = ShapeOnly(header);
    const glm::ivec3 size = header.size;
    const uint64_t plane = uint64_t(size.x) * uint64_t(size.y) * VoxelBytes(header.type);
    const int slab = int(std::clamp<uint64_t>(plane ? slabBytes / plane : 1, 1, uint64_t(size.z)));
    for (int z = 0; z < size.z; z += slab)
        CountInto(source.Read({glm::ivec3(0, 0, z),
                               glm::ivec3(size.x, size.y, std::min(z + slab, size.z))}),
                  normalized, bins.data());
    return bins;
}

ContrastWindow PercentileWindow(const std::vector<uint64_t> &histogram, double percent) {
    if (!(percent >= 0.0 && percent < 50.0))
        throw Error("auto-contrast: " + std::to_string(percent) + " is outside 0 to 50 percent");
    uint64_t total = 0;
    for (uint64_t c : histogram) total += c;
    ContrastWindow w;
    if (total == 0 || histogram.empty()) return w;
    const double bins = double(histogram.size());
    // The k-th smallest value (1-based) lies in the first bin whose running count
    // reaches k.
    auto binOfRank = [&](uint64_t k) {
        uint64_t run = 0;
        for (size_t b = 0; b < histogram.size(); ++b) {
            run += histogram[b];
            if (run >= k) return b;
        }
        return histogram.size() - 1;
    };
    const uint64_t cut = uint64_t(std::floor(double(total) * percent / 100.0));
    const size_t lo = binOfRank(cut + 1), hi = binOfRank(total - cut);
    w.low = float(double(lo) / bins);
    w.high = float(double(hi + 1) / bins);
    return w;
}

void ApplyContrastWindow(const ContrastWindow &window, TransferFunction *tf) {
    tf->low = std::clamp(window.low, 0.0f, 1.0f);
    tf->offset = std::clamp(window.high, 1e-4f, 1.0f);
}

void AutoContrast(Scene &scene, VolumeProvider &volumes, double percent,
                  uint64_t memoryBudgetBytes) {
    for (Group &g : scene.layers)
        for (Channel &c : g.channels) {
            const int t = c.source.frame >= 0 ? c.source.frame : scene.frame;
            std::shared_ptr<const BrickSource> src =
                memoryBudgetBytes > 0 ? volumes.Bricks(c.source, t) : nullptr;
            if (src && !src->Resident() && src->Header().Bytes() > memoryBudgetBytes) {
                // Out of core: the range pass, then the counts, slab by slab.
                const uint64_t slab = std::max<uint64_t>(memoryBudgetBytes / 4, 1);
                VolumeHeader h = src->Header();
                if (!h.rangeKnown) MeasureRange(*src, &h, slab);
                ApplyContrastWindow(PercentileWindow(ScaledValueHistogram(*src, h, slab), percent),
                                    &c.tf);
                continue;
            }
            const Volume &v = volumes.Get(c.source, t);
            ApplyContrastWindow(PercentileWindow(ScaledValueHistogram(v), percent), &c.tf);
        }
}

}  // namespace fluoray
