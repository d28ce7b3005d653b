#include "cluster/brick_provider.h"

#include <algorithm>
#include <new>

#include "api/volume_ref.h"
#include "cluster/mpi_comm.h"
#include "core/brick_layout.h"
#include "core/error.h"
#include "io/brick_file.h"

namespace fluoray::cluster {

RankBrickProvider::RankBrickProvider(const MpiJob &job, const ReadOptions &options)
    : job_(job), options_(options), headers_(uint64_t(1) << 20, false, options) {}

const Volume &RankBrickProvider::Get(const VolumeRef &ref, int frameIn) {
    const int frame = ref.frame >= 0 ? ref.frame : frameIn;
    const DatasetInfo info = headers_.Info(ref.file);
    CheckVolumeRef(ref, frame, info.channels, info.frames);
    const auto key = std::make_tuple(ref.file, ref.channel, frame);
    auto it = entries_.find(key);
    if (it != entries_.end()) {
        it->second->used = true;
        return it->second->shape;
    }
    // A movie's reference time point first (every rank asks in the same order).
    const Volume *reference = nullptr;
    if (fixedFrame_ >= 0 && frame != fixedFrame_) {
        VolumeRef at = ref;
        at.frame = fixedFrame_;
        reference = &Get(at, fixedFrame_);
    }

    // 1. This rank's brick, read; a failure on any rank stops every rank here.
    auto entry = std::make_unique<Entry>();
    VolumeHeader header;
    std::string error;
    try {
        std::shared_ptr<BrickSource> source =
            OpenBrickSource(ref.file, options_, ref.channel, frame);
        header = source->Header();
        const std::vector<VoxelBox> bricks = SplitKd(header.size, job_.Size());
        entry->storedBox = WithGhost(bricks[size_t(job_.Rank())], header.size);
        entry->stored = source->Read(entry->storedBox);
        entry->stored.ComputeRange();
    } catch (const std::bad_alloc &) {
        error = ref.file + ": out of memory reading this rank's brick " + BoxText(entry->storedBox);
    } catch (const Error &e) {
        error = e.what();
    }
    job_.CheckAll(error);

    // 2. The whole volume's range: the ranks' stored boxes cover it.
    if (!header.rangeKnown) {
        float lo = entry->stored.dataMin, hi = entry->stored.dataMax;
        MPI_Allreduce(MPI_IN_PLACE, &lo, 1, MPI_FLOAT, MPI_MIN, CommOf(job_));
        MPI_Allreduce(MPI_IN_PLACE, &hi, 1, MPI_FLOAT, MPI_MAX, CommOf(job_));
        header.dataMin = lo, header.dataMax = hi;
        if (header.type == VoxelType::F32 && !header.rangeGiven) {
            header.rangeMin = lo;
            header.rangeMax = hi > lo ? hi : lo + 1.0f;
        }
        header.rangeKnown = true;
    }
    if (reference) {
        if (header.type == VoxelType::U16)
            header.headerMax = std::max(header.headerMax, MaxValue(*reference));
        if (header.type == VoxelType::F32 && !header.rangeGiven)
            header.rangeMin = reference->rangeMin, header.rangeMax = reference->rangeMax;
    }
    if (ref.spacing != glm::dvec3(0.0)) header.spacing = ref.spacing;
    entry->shape = ShapeOnly(header);
    ApplyRange(header, &entry->stored);
    entry->stored.spacing = header.spacing;
    const Volume &shape = entry->shape;
    entries_[key] = std::move(entry);
    return shape;
}

StoredVoxels RankBrickProvider::Stored(const Volume &volume, const VoxelBox &needed) {
    for (const auto &[key, e] : entries_)
        if (&e->shape == &volume) {
            if (!e->storedBox.Contains(needed))
                throw Error("MPI: this rank holds " + BoxText(e->storedBox) + ", not " +
                            BoxText(needed));
            return {&e->stored, e->storedBox};
        }
    return RankVoxels::Stored(volume, needed);
}

void RankBrickProvider::EndFrame() {
    for (auto it = entries_.begin(); it != entries_.end();) {
        const bool keep = it->second->used || std::get<2>(it->first) == fixedFrame_;
        it->second->used = false;
        it = keep ? std::next(it) : entries_.erase(it);
    }
}

size_t RankBrickProvider::BrickBytes() const {
    size_t bytes = 0;
    for (const auto &[key, e] : entries_) bytes += e->stored.bytes.size();
    return bytes;
}

}  // namespace fluoray::cluster
