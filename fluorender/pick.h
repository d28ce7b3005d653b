// FluoRender's pick of the voxel under the canvas centre, for its pinned rotation centre
// (FluoRenderCompat::pin): the one place fluoray marches a ray the way FluoRender's CPU
// code does, in double, outside the renderer.
#pragma once

#include <glm/glm.hpp>

#include "core/box.h"
#include "core/camera.h"
#include "core/transfer_function.h"
#include "core/volume.h"

namespace fluoray {

// FluoRender's pick of the voxel under the canvas centre (VolumePoint::GetPointVolume),
// restated: from the entry of the centre ray (camera.position + t·forward) into the
// volume's bounds it steps |spacing|/r, takes voxel floor(p/spacing) (skipping points
// outside `clip`, fractions per axis) and its transferred value u = A·t(v) (section 1
// steps 1–5, nearest voxel, no gradient); DVR accumulates 1 − (1 − u)^r "over" until the
// sum exceeds `threshold`, MIP keeps the largest u. *point is the chosen voxel's centre.
// When nothing passes, the centre ray's entry into the clip box is taken (FluoRender's
// GetPointVolumeBox). Returns false when the ray misses the clip box.
bool FluoRenderPick(const Volume &volume, const TransferFunction &tf, bool mip, const Box &clip,
                    const Camera &camera, double threshold, glm::dvec3 *point);

}  // namespace fluoray
