// Helpers shared by the imagespace/ operations: preparing dst and looping over rows of a
// region. Internal to imagespace/ (the conventions are stated in tone_map.h).
#pragma once

#include <algorithm>
#include <cstdint>

#include "core/image.h"
#include "core/parallel.h"

namespace fluoray::imagespace {

// The region an operation writes: roi clipped to the image, or the whole image when roi
// is the default. May be empty.
inline ROI ClipRoi(ROI roi, int width, int height) {
    if (roi.All()) return ROI{0, width, 0, height};
    ROI r{std::max(roi.x0, 0), std::min(roi.x1, width), std::max(roi.y0, 0),
          std::min(roi.y1, height)};
    if (r.x1 < r.x0) r.x1 = r.x0;
    if (r.y1 < r.y0) r.y1 = r.y0;
    return r;
}

// Makes dst a copy of src unless it already has src's size (the first step of every
// operation; a no-op when dst is src).
inline void PrepareDst(Image &dst, const Image &src) {
    if (&dst == &src) return;
    if (dst.width != src.width || dst.height != src.height || dst.rgba.size() != src.rgba.size() ||
        dst.depth.size() != src.depth.size())
        dst = src;
}

// True when the image's buffers agree with its size (a malformed Image is rejected, not
// read out of bounds).
inline bool WellFormed(const Image &image) {
    return image.width >= 0 && image.height >= 0 && image.rgba.size() == image.PixelCount() * 4 &&
           image.depth.size() == image.PixelCount();
}

inline bool SameSize(const Image &a, const Image &b) {
    return a.width == b.width && a.height == b.height;
}

// body(y) for each row of roi, rows in parallel.
template <typename F>
void ParallelRows(ROI roi, const F &body) {
    ParallelFor(int64_t(roi.Height()), [&](int64_t i) { body(roi.y0 + int(i)); });
}

}  // namespace fluoray::imagespace
