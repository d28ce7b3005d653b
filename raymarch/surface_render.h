// One channel rendered with mesh surfaces composited into its ray integral
// (integrator.h, IntegrateRay with hits). It is RenderChannel (render.h) with one step
// added per tile: the tile's rays are first traced through the meshes as Embree packets
// (embree_scene.h, TraceTile), then each pixel is integrated with its own hit list. For
// an orthographic camera the meshes are rasterized once per frame instead
// (primary_raster.h) and the tiles read their hits from that raster.
// Unless settings.reference is set, the fast marcher takes the frame where it composites
// surfaces itself (DVR through the packet marcher, packet_march.h, with the same
// CompositeSurfaceHits: the same image); the rest goes to the reference integrator. The
// scene renderer calls this whenever meshes are shown.
// Tiles and pixels are independent as in render.h: the image is the same for any
// thread count.
#pragma once

#include "core/camera.h"
#include "core/image.h"
#include "raymarch/embree_scene.h"
#include "raymarch/integrator.h"

namespace fluoray {

void RenderTileWithSurfaces(const MarchContext &ctx, const SurfaceLayer &surfaces, ROI tile,
                            ChannelImage *out);

ChannelImage RenderChannelWithSurfaces(const Volume &volume, const TransferFunction &tf,
                                       const MarchSettings &settings, const Camera &camera,
                                       const SurfaceLayer &surfaces);

}  // namespace fluoray
