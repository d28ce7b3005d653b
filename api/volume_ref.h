// What both volume providers do with a VolumeRef (render/scene_renderer.h): check it
// against the file's channels and time points, and show a volume at a voxel size other
// than its file's (a FluoRender project's `res`) without copying its voxels.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <tuple>

#include "core/scene.h"
#include "core/volume.h"
#include "io/format.h"

namespace fluoray {

// Throws fluoray::Error naming the file when `ref.series` is not a series selection (an
// index of at most 2^30 or a name that is not blank), or `ref.channel` or time point `t`
// is not one of its `channels` and `frames`. Whether the series exists is the reader's
// to say.
void CheckVolumeRef(const VolumeRef &ref, int t, int channels, int frames);
// Throws fluoray::Error naming the file when `ref.series` is not a series selection.
void CheckSeries(const VolumeRef &ref);

// The dataset address (io/format.h) of a reference: the key the providers read and
// cache the datasets of a scene's channels by, one per file and series.
std::string DatasetAddress(const VolumeRef &ref);

// Volumes under a VolumeRef's voxel size, each sharing its original's voxels.
class RespacedVolumes {
  public:
    // `volume` itself when ref.spacing is (0, 0, 0) or equals its own; else a view of its
    // voxels with ref.spacing, kept until Clear(). `owner` keeps the voxels alive.
    const Volume &Get(const Volume &volume, const VolumeRef &ref, int t,
                      std::shared_ptr<const void> owner = nullptr);
    void Clear() { views_.clear(); }

  private:
    std::map<std::tuple<std::string, int, int>, Volume> views_;  // by (file, channel, t)
};

}  // namespace fluoray
