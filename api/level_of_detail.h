// The level-of-detail rule for multiresolution files (OME-Zarr, Imaris): which level a
// frame reads when no level is forced (ReadOptions::level, --level).
//
// The pixel footprint is the width in world units that one pixel covers where the
// volume is nearest the eye:
//   orthographic: 2·halfHeight / height (the window height over the image height);
//   perspective:  2·d·halfHeight / height, d the eye-space depth of the nearest corner
//                 of the volume's bounds (0 when the eye plane cuts the bounds).
// A level's voxel size is the largest of its spacings along the axes it coarsens (those
// whose spacing exceeds level 0's; an axis kept at full resolution, such as z in a stack
// downsampled in x and y only, loses nothing and does not count). The rule picks the
// coarsest level whose voxel size is at most the footprint (× (1 + 1e-9), so a voxel of
// exactly one pixel counts): its voxels then project to between half a pixel and one
// pixel when levels halve, and a coarser level would put more than one pixel's width
// inside a voxel. When no coarser level qualifies (zoomed in), level 0.
//
// A 1024² view of a volume 16 times wider than 1024 voxels thus reads level 4, 1/4096 of
// the voxels; a movie that zooms in moves to finer levels frame by frame.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "core/box.h"
#include "core/camera.h"
#include "core/dataset.h"
#include "core/scene.h"
#include "render/scene_renderer.h"

namespace fluoray {

// World width of one pixel where `bounds` is nearest the eye (0 if the eye plane cuts it).
double PixelFootprint(const Camera &camera, const Box &bounds);

// The rule above; 0 for an empty level list.
int ChooseLevel(const std::vector<LevelInfo> &levels, const Camera &camera, const Box &bounds);

// The level each multiresolution dataset among `scene`'s visible channels is read at for
// this frame, keyed by dataset address (api/volume_ref.h: a file and its series):
// `forced` when ≥ 0, else ChooseLevel for the scene's camera over the bounds of every
// visible channel. Bounds come from the datasets' headers (volumes.Info of the address):
// a multiresolution file spans level 0's extent at every level (LevelSpacing), so the
// camera does not depend on the level chosen. Datasets without levels are not listed.
std::map<std::string, int> FrameLevels(const Scene &scene, VolumeProvider &volumes, int forced);

// The voxel size level `level` is rendered at: level 0's extent (size × spacing, as
// `info` states it) over the level's size, so that every level covers the same box.
glm::dvec3 LevelSpacing(const DatasetInfo &info, int level);

}  // namespace fluoray
