// The volumes every session of a service renders from: time points of lazily opened
// datasets (io/lazy_dataset.h) kept in memory, least recently used first out, within one
// byte budget (--cache-mb) shared by all files and sessions.
//
// Memory, stated once: the voxel bytes of the time points in the cache stay within the
// budget, plus the time points renders hold at that moment (a render pins what it reads
// until it ends, so a frame larger than the budget can still be shown; it is then
// dropped). Stats().peakBytes records the maximum.
//
// Multiresolution files (OME-Zarr, Imaris) are kept one entry per level and time point:
// a render reads the level the level-of-detail rule picks for its view (Pins::BeginFrame,
// api/level_of_detail.h), as `fluoray render` does. A volume whose voxels exceed the
// budget is not read whole: the render marches it brick by brick from its file
// (RenderOptions::memoryBudgetBytes, docs/out_of_core.md), with its bricks in a brick
// cache of the same budget shared by every render.
//
// Thread safe. A render gets its volumes through a Pins object (a VolumeProvider) that
// holds them for the length of the render.
#pragma once

#include <cstdint>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "api/file_bricks.h"
#include "core/dataset.h"
#include "io/frame_cache.h"
#include "io/lazy_dataset.h"
#include "render/brick_cache.h"
#include "render/scene_renderer.h"

namespace fluoray::serve {

struct VolumeCacheStats {
    uint64_t hits = 0, misses = 0, evictions = 0;
    uint64_t bytes = 0, peakBytes = 0, budgetBytes = 0;
};

class VolumeCache {
  public:
    explicit VolumeCache(uint64_t budgetBytes)
        : budget_(budgetBytes), bricks_(std::make_shared<BrickCache>(budgetBytes)) {}

    // The header of a file (opened once; headers stay open, voxels do not); for a
    // multiresolution file, level 0's with every level listed.
    DatasetInfo Info(const std::string &file);
    // Time point t of a file (at `level` of a multiresolution file), read if it is not in
    // memory. Throws fluoray::Error naming the file (a read error, a time point or level
    // that does not exist).
    FramePtr Frame(const std::string &file, int t, int level = 0);
    // The brick source of a volume whose voxels exceed the budget (at `level` of a
    // multiresolution file, under `spacing` when not zero), or null: then it is read whole.
    std::shared_ptr<const BrickSource> Bricks(const VolumeRef &ref, int t, int level);

    VolumeCacheStats Stats() const;
    BrickCacheStats BrickStats() const { return bricks_->Stats(); }

    // VolumeProvider for one render: holds every frame it hands out until destroyed.
    class Pins : public VolumeProvider {
      public:
        explicit Pins(VolumeCache &cache) : cache_(cache) { brickCache = cache.bricks_; }
        // The levels of the frame's multiresolution files (the level-of-detail rule).
        void BeginFrame(const Scene &scene) override;
        const Volume &Get(const VolumeRef &ref, int frame) override;
        const Mesh &GetMesh(const std::string &file) override;
        DatasetInfo Info(const std::string &file) override { return cache_.Info(file); }
        std::shared_ptr<const BrickSource> Bricks(const VolumeRef &ref, int frame) override;
        // The options a render through these pins takes: the cache's budget as the
        // out-of-core threshold (RenderOptions::memoryBudgetBytes).
        RenderOptions Options() const;
        // The level a file is read at in this frame (0: none chosen, or not multiscale).
        int LevelOf(const std::string &file) const;
        // Time spent getting frames from the cache (reading files, waiting for reads).
        double ReadMs() const { return readMs_; }

      private:
        VolumeCache &cache_;
        double readMs_ = 0.0;
        std::map<std::string, int> levels_;                           // this frame's, by file
        std::map<std::tuple<std::string, int, int>, FramePtr> pins_;  // file, level, t
        std::map<std::tuple<std::string, int, int, int>, Volume> respaced_;
        std::map<std::string, Mesh> meshes_;
    };

  private:
    LazyDataset &Open(const std::string &file, int level);  // under mutex_
    void Evict();                                           // under mutex_

    const uint64_t budget_;
    mutable std::mutex mutex_;
    // Opening and reading happen under this lock: one read at a time, so two sessions
    // asking for the same time point read it once.
    std::mutex readMutex_;
    std::map<std::pair<std::string, int>, std::unique_ptr<LazyDataset>> open_;  // file, level
    std::set<std::pair<std::string, int>> fixed_;  // value range fixed (under readMutex_)
    std::mutex bricksMutex_;
    std::map<int, std::unique_ptr<FileBricks>> fileBricks_;  // by level (under bricksMutex_)
    std::shared_ptr<BrickCache> bricks_;
    using Key = std::tuple<std::string, int, int>;  // file, level, t
    std::list<Key> lru_;                            // front: most recent
    struct Entry {
        FramePtr frame;
        std::list<Key>::iterator lru;
    };
    std::map<Key, Entry> entries_;
    VolumeCacheStats stats_;
};

}  // namespace fluoray::serve
