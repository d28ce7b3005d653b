// Rendering one channel into a ChannelImage, in three layers (STYLE.md): IntegrateRay
// (integrator.h) for one ray, RenderTile for one fixed tile of pixels, RenderChannel
// over all tiles in parallel. Tiles are fixed 16×16 squares whatever the thread count,
// and every pixel is computed on its own, so the image is bit-identical for any number
// of threads.
#pragma once

#include "core/camera.h"
#include "core/image.h"
#include "raymarch/integrator.h"

namespace fluoray {

constexpr int kTileSize = 16;

void RenderTile(const MarchContext &ctx, ROI tile, ChannelImage *out);

ChannelImage RenderChannel(const Volume &volume, const TransferFunction &tf,
                           const MarchSettings &settings, const Camera &camera);

}  // namespace fluoray
