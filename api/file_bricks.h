// The brick sources of data files (io/brick_file.h) as both volume providers hand them
// to the out-of-core renderer (VolumeProvider::Bricks, render/scene_renderer.h): one source
// per dataset address (file and series), channel and time point whose volume exceeds the memory
// budget, opened once (headers only) and kept (the most recent kMaxOpen: each holds its file open),
// under the VolumeRef's voxel size when it overrides the file's.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "core/brick_source.h"
#include "core/scene.h"
#include "io/format.h"

namespace fluoray {

class FileBricks {
  public:
    static constexpr size_t kMaxOpen = 64;

    // Sources only for volumes of more than `minBytes` voxel bytes (the memory budget).
    FileBricks(const ReadOptions &options, uint64_t minBytes)
        : options_(options), minBytes_(minBytes) {}
    // Null when the volume fits in minBytes, the file has no brick reader, or it stands
    // for a series of files. `level` ≥ 0: that level of a multiresolution file (else the
    // options' level). Throws fluoray::Error naming the file for a channel or time point
    // it does not have.
    std::shared_ptr<const BrickSource> Get(const VolumeRef &ref, int t, int level = -1);

  private:
    using Key = std::tuple<std::string, int, int, int>;  // address, channel, t, level
    ReadOptions options_;
    uint64_t minBytes_;
    std::map<Key, std::shared_ptr<const BrickSource>> open_;
    std::vector<Key> order_;  // open_'s keys, oldest first
    // By address and level: bricked (a reader, over minBytes).
    std::map<std::pair<std::string, int>, bool> readable_;
};

}  // namespace fluoray
