#include "imagespace/composite.h"

#include "core/error.h"
#include "imagespace/image_op.h"

namespace fluoray {

namespace {

template <typename Op>
bool Binary(Image &dst, const Image &a, const Image &b, ROI roi, const Op &op) {
    if (!imagespace::WellFormed(a) || !imagespace::WellFormed(b) || !imagespace::SameSize(a, b))
        return false;
    // When dst is b but not a, PrepareDst would not copy; it only resizes a dst of the
    // wrong size, which b (same size as a) is not. Reading a[i], b[i] before writing dst[i]
    // keeps every aliasing case correct.
    imagespace::PrepareDst(dst, a);
    const ROI r = imagespace::ClipRoi(roi, a.width, a.height);
    imagespace::ParallelRows(r, [&](int y) {
        for (int x = r.x0; x < r.x1; ++x) {
            const size_t i = a.Index(x, y);
            glm::vec4 c = op(a.Pixel(x, y), b.Pixel(x, y));
            float z = std::min(a.depth[i], b.depth[i]);
            dst.SetPixel(x, y, c);
            dst.depth[i] = z;
        }
    });
    return true;
}

template <typename F>
Image Value(const char *name, const Image &a, const Image &b, F f) {
    Image dst;
    if (!f(dst, a, b, ROI{})) throw Error(std::string(name) + ": image sizes differ");
    return dst;
}

}  // namespace

// Lambdas, not function pointers, so the per-pixel operation is inlined.
bool Add(Image &dst, const Image &a, const Image &b, ROI roi) {
    return Binary(dst, a, b, roi, [](glm::vec4 x, glm::vec4 y) { return AddPixel(x, y); });
}
bool Over(Image &dst, const Image &front, const Image &back, ROI roi) {
    return Binary(dst, front, back, roi, [](glm::vec4 x, glm::vec4 y) { return OverPixel(x, y); });
}
Image Add(const Image &a, const Image &b) {
    return Value("Add", a, b,
                 [](Image &d, const Image &x, const Image &y, ROI r) { return Add(d, x, y, r); });
}
Image Over(const Image &front, const Image &back) {
    return Value("Over", front, back,
                 [](Image &d, const Image &x, const Image &y, ROI r) { return Over(d, x, y, r); });
}
}  // namespace fluoray
