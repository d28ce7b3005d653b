// The volumes of one rank of `mpirun -np N fluoray render`: every volume the frame asks
// for is cut into N bricks (SplitKd, core/brick_layout.h) and this rank reads only its
// own brick with its ghost voxels, through the file's brick source (io/brick_file.h:
// TIFF stacks a plane and a strip at a time; formats without a brick reader are read
// whole). The renderer gets the volume's shape without voxels (ShapeOnly) for the camera
// and the march set-up; RankMarcher (rank_marcher.h) finds the brick behind it.
//
// The value range of a volume whose file does not state it is the ranks' measured ranges
// combined (MPI_Allreduce), which is the whole volume's: each rank reads every voxel of
// its brick anyway. A brick that cannot be read, or does not fit in memory, ends every
// rank with that rank's message (MpiJob::CheckAll).
#pragma once

#include <map>
#include <memory>
#include <string>
#include <tuple>

#include "api/lazy_provider.h"
#include "cluster/mpi_job.h"
#include "cluster/rank_marcher.h"
#include "core/brick_source.h"
#include "io/format.h"

namespace fluoray::cluster {

class RankBrickProvider : public VolumeProvider, public RankVoxels {
  public:
    RankBrickProvider(const MpiJob &job, const ReadOptions &options);

    // Collective (every rank asks for the same volumes in the same order, as the frame
    // does): this rank's brick read, the range combined.
    const Volume &Get(const VolumeRef &ref, int frame) override;
    const Mesh &GetMesh(const std::string &file) override { return headers_.GetMesh(file); }
    DatasetInfo Info(const std::string &file) override { return headers_.Info(file); }

    StoredVoxels Stored(const Volume &volume, const VoxelBox &needed) override;

    // Movies (brick_movie.h): every time point's value range fixed from time point
    // `frame`'s, as one process fixes a movie's from its first (LazyDataset::FixRange:
    // u16 maxima at least the reference's, f32 ranges the reference's unless given). The
    // reference's bricks are read (collectively) before any other time point's.
    void FixRanges(int frame) { fixedFrame_ = frame; }
    // Drops the bricks no Get asked for since the last EndFrame (a movie's earlier time
    // points), keeping the reference time point's. Not collective.
    void EndFrame();

    // Bytes of voxels this rank holds (its bricks and ghosts), for the benchmark.
    size_t BrickBytes() const;

  private:
    struct Entry {
        Volume shape;  // the whole volume, no voxels: what the renderer sees
        Volume stored;
        VoxelBox storedBox;
        bool used = true;  // asked for since the last EndFrame
    };
    const MpiJob &job_;
    ReadOptions options_;
    LazyProvider headers_;  // headers and meshes; its voxels are never read
    std::map<std::tuple<std::string, int, int>, std::unique_ptr<Entry>> entries_;
    int fixedFrame_ = -1;  // FixRanges; -1: each time point its own range
};

}  // namespace fluoray::cluster
