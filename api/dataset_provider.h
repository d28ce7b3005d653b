// VolumeProvider over whole datasets read with io/ReadDataset, each file read once.
// Multiresolution files (OME-Zarr, Imaris) are read one level at a time: the level
// ReadOptions::level forces, else the one FrameLevels (api/level_of_detail.h) picks for
// the frame's view in BeginFrame; Info gives their headers without reading voxels.
#pragma once

#include <map>
#include <string>
#include <tuple>

#include "api/file_bricks.h"
#include "api/volume_ref.h"
#include "core/dataset.h"
#include "io/format.h"
#include "render/scene_renderer.h"

namespace fluoray {

class DatasetProvider : public VolumeProvider {
  public:
    // `options` apply to every file read (series, scene, f32 range, default spacing).
    // A file with a brick reader whose voxels exceed `memoryBudgetBytes` (> 0) is never
    // read whole by Info: its header comes from the file's headers (io/lazy_dataset.h),
    // and the renderer reads it through Bricks (the out-of-core path).
    explicit DatasetProvider(const ReadOptions &options = {}, uint64_t memoryBudgetBytes = 0)
        : options_(options), budget_(memoryBudgetBytes), bricks_(options, memoryBudgetBytes) {}
    // Reads (once) and returns the dataset of a file or a dataset address (io/format.h).
    const Dataset &Load(const std::string &file);
    // Registers a dataset made in memory (the demo's phantom) under a name.
    void Add(const std::string &name, Dataset dataset);
    const Volume &Get(const VolumeRef &ref, int frame) override;
    // Reads (once) a mesh file with io/obj.h.
    const Mesh &GetMesh(const std::string &file) override;
    DatasetInfo Info(const std::string &file) override;
    void BeginFrame(const Scene &scene) override;
    // The level a multiresolution file (or dataset address) was last read at (-1: none
    // yet, or not one).
    int LevelOf(const std::string &file) const;
    // A multiresolution file's at the frame's level (BeginFrame), under level 0's extent.
    std::shared_ptr<const BrickSource> Bricks(const VolumeRef &ref, int frame) override;

  private:
    // Every map is keyed by dataset address (a file, or a file and its series), so that a
    // channel's series and the frame's level compose.
    bool IsMultiscale(const std::string &address);
    std::map<std::string, bool> multiscale_;      // address → OME-Zarr or Imaris
    std::map<std::string, DatasetInfo> headers_;  // their headers (level 0, defaults applied)
    std::map<std::string, int> frameLevel_;       // the level this frame reads
    std::map<std::string, std::pair<int, Dataset>> levelData_;  // the level read, per address
    ReadOptions options_;
    uint64_t budget_ = 0;
    FileBricks bricks_;
    std::map<std::string, Dataset> datasets_;
    std::map<std::string, Mesh> meshes_;
    RespacedVolumes respaced_;  // VolumeRefs that override the voxel size
};

}  // namespace fluoray
