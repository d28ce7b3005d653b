// VolumeProvider over whole datasets read with io/ReadDataset, each file read once.
#pragma once

#include <map>
#include <string>
#include <tuple>

#include "api/volume_ref.h"
#include "core/dataset.h"
#include "io/format.h"
#include "render/scene_renderer.h"

namespace fluoray {

class DatasetProvider : public VolumeProvider {
  public:
    // `options` apply to every file read (series, scene, f32 range, default spacing).
    explicit DatasetProvider(const ReadOptions &options = {}) : options_(options) {}
    // Reads (once) and returns the dataset of a file.
    const Dataset &Load(const std::string &file);
    // Registers a dataset made in memory (the demo's phantom) under a name.
    void Add(const std::string &name, Dataset dataset);
    const Volume &Get(const VolumeRef &ref, int frame) override;
    // Reads (once) a mesh file with io/obj.h.
    const Mesh &GetMesh(const std::string &file) override;
    DatasetInfo Info(const std::string &file) override { return Load(file).info; }

  private:
    ReadOptions options_;
    std::map<std::string, Dataset> datasets_;
    std::map<std::string, Mesh> meshes_;
    RespacedVolumes respaced_;  // VolumeRefs that override the voxel size
};

}  // namespace fluoray
