#include "imagespace/shading_overlay.h"

#include "core/error.h"
#include "imagespace/image_op.h"

namespace fluoray {

bool ShadingOverlay(Image &dst, const Image &mip, const Image &shadedWhite, ROI roi) {
    if (!imagespace::WellFormed(mip) || !imagespace::WellFormed(shadedWhite) ||
        !imagespace::SameSize(mip, shadedWhite))
        return false;
    imagespace::PrepareDst(dst, mip);
    const ROI r = imagespace::ClipRoi(roi, mip.width, mip.height);
    imagespace::ParallelRows(r, [&](int y) {
        for (int x = r.x0; x < r.x1; ++x) {
            dst.SetPixel(x, y, ShadingOverlayPixel(mip.Pixel(x, y), shadedWhite.Pixel(x, y)));
            dst.depth[mip.Index(x, y)] = mip.depth[mip.Index(x, y)];
        }
    });
    return true;
}

Image ShadingOverlay(const Image &mip, const Image &shadedWhite) {
    Image dst;
    if (!ShadingOverlay(dst, mip, shadedWhite)) throw Error("ShadingOverlay: image sizes differ");
    return dst;
}

}  // namespace fluoray
