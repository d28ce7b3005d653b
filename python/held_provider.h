// HeldProvider: the VolumeProvider behind fluoray.render. It serves datasets the Python
// side holds (arrays wrapped by fluoray.Volume, files opened by fluoray.open) by the
// name a scene's channels give as their `file`, and meshes by the name of their layer's
// `file`. A scene's files are opened (LoadFile) when the scene is; nothing else is read
// during a render, except that a multiresolution file (OME-Zarr, Imaris), held at level 0,
// is rendered at the level the level-of-detail rule picks for the frame's view
// (BeginFrame, api/level_of_detail.h), as `fluoray render` renders it: that level is read
// on first use and kept, one level besides level 0 per file.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <tuple>

#include "core/dataset.h"
#include "core/image.h"
#include "render/scene_renderer.h"

namespace fluoray::python {

class HeldProvider : public VolumeProvider {
  public:
    // HeldProvider Public Methods
    void AddDataset(const std::string &name, std::shared_ptr<const Dataset> dataset);
    void AddMesh(const std::string &name, std::shared_ptr<const Mesh> mesh);
    bool HasDataset(const std::string &name) const { return datasets_.count(name) > 0; }
    bool HasMesh(const std::string &name) const { return meshes_.count(name) > 0; }
    std::shared_ptr<const Dataset> FindDataset(const std::string &name) const;
    // Reads a data file (io/ReadDataset) and holds it under its path, unless held already.
    std::shared_ptr<const Dataset> LoadFile(const std::string &path);

    void BeginFrame(const Scene &scene) override;
    const Volume &Get(const VolumeRef &ref, int frame) override;
    // The level a held file was last rendered at (0: level 0, or not multiresolution).
    int LevelOf(const std::string &file) const;
    const Mesh &GetMesh(const std::string &file) override;
    // A held dataset's info; a file not held yet is read first (LoadFile).
    DatasetInfo Info(const std::string &file) override;

    // One render at a time per provider (the adjusted volumes and the mesh BVH cache are
    // per provider); different providers render concurrently.
    std::mutex &RenderMutex() { return renderMutex_; }

    // ≥ 0: every time point is shown with the u16 maximum and f32 range of this one, as a
    // movie fixes them (api/movie.h, io/lazy_dataset.h FixRange); −1: each its own.
    int rangeFrame = -1;

    // A FluoRender project's compatibility settings (core/scene.h FluoRenderCompat),
    // which scene JSON does not carry: given back to every scene rendered here.
    std::optional<FluoRenderCompat> compat;

  private:
    // HeldProvider Private Members
    std::map<std::string, std::shared_ptr<const Dataset>> datasets_;
    std::map<std::string, std::shared_ptr<const Mesh>> meshes_;
    std::map<std::string, int> frameLevel_;  // the frame's level, per multiresolution file
    std::map<std::string, std::pair<int, std::shared_ptr<const Dataset>>> levelData_;
    // Volumes shown with another spacing (the VolumeRef's) or value range (rangeFrame's)
    // than the dataset's: the held voxels, borrowed; by (file, channel, time, spacing,
    // range frame, level).
    std::map<std::tuple<std::string, int, int, double, double, double, int, int>, Volume> adjusted_;
    std::mutex renderMutex_;
};

}  // namespace fluoray::python
