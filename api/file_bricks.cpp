#include "api/file_bricks.h"

#include "api/volume_ref.h"
#include "io/brick_file.h"
#include "io/series.h"

namespace fluoray {

namespace {

// A source under another voxel size (a FluoRender project's `res`): the same voxels.
class RespacedSource final : public BrickSource {
  public:
    RespacedSource(std::shared_ptr<const BrickSource> s, glm::dvec3 spacing)
        : source_(std::move(s)), header_(source_->Header()) {
        header_.spacing = spacing;
    }
    const VolumeHeader &Header() const override { return header_; }
    Volume Read(const VoxelBox &box) const override {
        Volume v = source_->Read(box);
        v.spacing = header_.spacing;
        return v;
    }
    glm::ivec3 ChunkShape() const override { return source_->ChunkShape(); }
    std::string Name() const override { return source_->Name(); }
    size_t BytesRead() const override { return source_->BytesRead(); }

  private:
    std::shared_ptr<const BrickSource> source_;
    VolumeHeader header_;
};

}  // namespace

std::shared_ptr<const BrickSource> FileBricks::Get(const VolumeRef &ref, int frame, int level) {
    const int t = ref.frame >= 0 ? ref.frame : frame;
    if (minBytes_ == 0) return nullptr;
    // Keyed by dataset address (a channel's own series is another volume of the file) and
    // level.
    const std::string address = DatasetAddress(ref);
    const auto key = std::make_tuple(address, ref.channel, t, level);
    auto it = open_.find(key);
    if (it != open_.end()) return it->second;
    auto known = readable_.find({address, level});
    if (known != readable_.end() && !known->second) return nullptr;
    // A file named like a member of a series stands for the series (io/series.h): its
    // time points are other files, read whole.
    std::shared_ptr<const BrickSource> src;
    if (!(options_.series && !FindSeries(ref.file).empty())) {
        ReadOptions options = options_;
        const std::string path = ResolveDatasetAddress(address, &options);
        if (level >= 0) options.level = level;
        src = OpenFileBrickSource(path, options, ref.channel, t);
    }
    // Every channel and time point of an address (at a level) has one size: decided once.
    if (src && src->Header().Bytes() <= minBytes_) src = nullptr;
    readable_[{address, level}] = src != nullptr;
    if (!src) return nullptr;
    if (ref.spacing != glm::dvec3(0.0) && ref.spacing != src->Header().spacing)
        src = std::make_shared<RespacedSource>(src, ref.spacing);
    if (order_.size() >= kMaxOpen) {
        open_.erase(order_.front());
        order_.erase(order_.begin());
    }
    open_[key] = src;
    order_.push_back(key);
    return src;
}

}  // namespace fluoray
