// VolumeProvider over lazy datasets and their frame caches (io/lazy_dataset.h,
// io/frame_cache.h): a movie's time points are read when first rendered, kept within a
// memory budget shared equally by the files, and read ahead on a background thread.
// The frames handed to the renderer stay held ("pinned") until ReleaseFrames(), so the
// references RenderScene keeps during one frame remain valid.
// Multiresolution files (OME-Zarr, Imaris) are read one level at a time: the level
// ReadOptions::level forces, else the one FrameLevels (api/level_of_detail.h) picks for
// each frame's view (BeginFrame), so a movie that zooms moves between levels; the file's
// cache then holds the frame's level only. Until the first frame picks one, such a file
// is read at its coarsest level (the movie's range reference comes from there); Info
// gives its header at level 0.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "api/file_bricks.h"
#include "api/volume_ref.h"
#include "io/frame_cache.h"
#include "io/lazy_dataset.h"
#include "render/scene_renderer.h"

namespace fluoray {

class LazyProvider : public VolumeProvider {
  public:
    // `options` apply to every file opened (series, slice spacing, f32 range, ...).
    // `memoryBudgetBytes` (> 0): the renderer's out-of-core budget (RenderOptions); a file
    // whose channel volumes exceed it and that has a brick reader is never read ahead
    // whole (the renderer reads its bricks through Bricks).
    LazyProvider(uint64_t budgetBytes, bool readAhead = true, const ReadOptions &options = {},
                 uint64_t memoryBudgetBytes = 0)
        : budget_(budgetBytes),
          readAhead_(readAhead),
          options_(options),
          memoryBudget_(memoryBudgetBytes),
          bricks_(options, memoryBudgetBytes) {}

    // Opens every file a movie will use (headers only; files or dataset addresses, as
    // SceneFiles gives them); the budget is split among them.
    void Open(const std::vector<std::string> &files);
    LazyDataset &Dataset(const std::string &file);
    FrameCache &Cache(const std::string &file);
    const std::vector<std::string> &Files() const { return files_; }

    const Volume &Get(const VolumeRef &ref, int frame) override;
    void BeginFrame(const Scene &scene) override;
    // The level a multiresolution file (or dataset address) is read at (-1: not one).
    int LevelOf(const std::string &file) const;
    // Meshes are read once (io/obj.h) and kept for the whole movie.
    const Mesh &GetMesh(const std::string &file) override;
    // Opens the file (headers only) if the movie has not yet.
    DatasetInfo Info(const std::string &file) override;
    // A multiresolution file's at the frame's level, under level 0's extent.
    std::shared_ptr<const BrickSource> Bricks(const VolumeRef &ref, int frame) override;
    // Whether the renderer reads a file (dataset address) brick by brick (over the memory
    // budget, with a brick reader): its frames are then never read whole (no read-ahead, no range
    // fix). `level` ≥ 0: at that level of a multiresolution file (else at the level it is open).
    bool Bricked(const std::string &address, int level = -1);
    // Lets go of the frames handed out since the last call (call between movie frames).
    void ReleaseFrames() {
        pins_.clear();
        respaced_.Clear();
    }
    // The time points needed next, soonest first, for every file's read-ahead.
    void SetSchedule(const std::vector<int> &timePoints);

    // Summed over the files.
    FrameCacheStats Stats() const;
    double GetSeconds() const { return getSeconds_; }  // time inside Get (reads, waits)

  private:
    struct Open_ {
        std::unique_ptr<LazyDataset> dataset;
        std::unique_ptr<FrameCache> cache;
        int level = -1;         // multiresolution files: the level read
        DatasetInfo levelZero;  // and their header at level 0
        uint64_t share = 0;     // the cache's budget
    };
    // A cache over a dataset address read at `level` (-1: as the options say).
    Open_ OpenLevel(const std::string &address, int level, uint64_t share);
    // By dataset address (a file, or a file and its series), as open_ and pins_.
    std::map<std::string, int> frameLevel_;
    uint64_t budget_;
    bool readAhead_;
    ReadOptions options_;
    uint64_t memoryBudget_ = 0;
    FileBricks bricks_;
    std::vector<std::string> files_;
    std::map<std::string, Open_> open_;
    std::map<std::pair<std::string, int>, FramePtr> pins_;
    RespacedVolumes respaced_;  // VolumeRefs that override the voxel size
    std::map<std::string, Mesh> meshes_;
    double getSeconds_ = 0.0;
};

// A default cache budget: a quarter of MemAvailable (/proc/meminfo), 1 GiB when unknown.
uint64_t DefaultCacheBytes();

}  // namespace fluoray
