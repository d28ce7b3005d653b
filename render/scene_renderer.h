// Rendering a Scene to an Image (DESIGN.md, "The renderer, per frame"):
//   1. resolve the camera from the union of the channels' volume bounds;
//   2. per layer (group): a depth group is one march over all its channels; a layered
//      or composite group marches each channel alone;
//   3. per channel (or depth group) in image space: colour-mapped MIP mapping, shading
//      overlay, shadow overlay, then the group's tone map;
//   4. channels of a group combined by its mode (over in list order, or added), groups
//      combined by the view's mode, then the view-level pass onto the background.
// This is the only place that hands ChannelImages from raymarch/ to imagespace/.
#pragma once

#include <memory>
#include <vector>

#include "core/brick_source.h"
#include "core/dataset.h"
#include "core/image.h"
#include "core/mesh.h"
#include "core/scene.h"
#include "raymarch/embree_scene.h"
#include "render/render_options.h"

namespace fluoray {

class BrickCache;

// Where the renderer gets voxels: the CLI implements it over io/ (files, series, caches).
class VolumeProvider {
  public:
    virtual ~VolumeProvider() = default;
    // Called by RenderScene with the frame's scene before it asks for any volume: a
    // provider over multiresolution files picks the level each is read at for this view
    // (api/level_of_detail.h). The default does nothing.
    virtual void BeginFrame(const Scene &) {}
    // The volume of `ref` at time point `frame` (ref.frame, if ≥ 0, overrides it).
    // Throws fluoray::Error naming the file when it cannot be read.
    virtual const Volume &Get(const VolumeRef &ref, int frame) = 0;
    // The mesh geometry of a file (Scene::meshes; look and transform come from the
    // scene). Throws fluoray::Error naming the file; the default has no mesh reader.
    virtual const Mesh &GetMesh(const std::string &file);
    // What a data file holds (size, channels, time points, spacing), from its header
    // where the provider can; `file` may be a dataset address (io/format.h: a file and
    // one of its series). Throws fluoray::Error naming the file; the default has no
    // reader.
    virtual DatasetInfo Info(const std::string &file);
    // The volume of `ref` at time point `frame` as a source of bricks read from its file
    // without the rest (io/brick_file.h), for the out-of-core path (RenderOptions::
    // memoryBudgetBytes); null when the provider has no brick reader for it (the renderer
    // then loads it with Get). Opening reads headers only. The default has none.
    virtual std::shared_ptr<const BrickSource> Bricks(const VolumeRef &ref, int frame);

    // The BVH of the last mesh set rendered (RenderScene), kept so that the frames of a
    // movie with the same meshes build it once. Not for other callers.
    struct MeshSceneCache {
        std::vector<MeshLayer> layers;
        std::shared_ptr<const EmbreeScene> scene;
    } meshSceneCache;
    // The bricks of out-of-core volumes, kept across the frames of a movie within the
    // memory budget (render/brick_cache.h). Not for other callers.
    std::shared_ptr<BrickCache> brickCache;
};

// The camera the scene describes, framing `bounds` (world units).
Camera SceneCameraFor(const Scene &scene, const Box &bounds);

// World bounds of every visible channel's volume (their union); a volume over the
// options' memory budget is asked for its header only.
Box SceneBounds(const Scene &scene, VolumeProvider &volumes, const RenderOptions &options = {});

// The frame: the one path from a scene to an image that the CLI, the service and the
// Python module share. Throws fluoray::Error (naming the file) when a volume cannot be read.
Image RenderScene(const Scene &scene, VolumeProvider &volumes, const RenderOptions &options = {});

}  // namespace fluoray
