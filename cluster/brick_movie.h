// Movie frames of one volume split into bricks across the ranks (`mpirun -np N fluoray
// movie FILE --bricks`): for a volume too large for one node, every rank draws every
// frame from its own brick (RankBrickProvider reads it, RankMarcher combines the ranks'
// marches: rank_marcher.h) and rank 0 writes the frames in order, so the files (image
// sequences and videos) are those one process writes.
//
// The movie's rules are api/movie.h's: the plan, value ranges fixed from the first
// planned time point unless perFrameRange, --resume (rank 0 looks for the frames on disk
// and tells the others), --stop-after, --skip-bad-frames (a time point no rank can use:
// every rank skips it, since a brick that cannot be read ends the read on every rank).
// Each frame ends at a collective status check after rank 0's write, so a frame that
// cannot be written stops every rank with rank 0's message. Progress is rank 0's.
#pragma once

#include <vector>

#include "api/movie.h"
#include "cluster/brick_provider.h"
#include "cluster/mpi_job.h"
#include "cluster/rank_marcher.h"

namespace fluoray::cluster {

// Collective. The statistics are rank 0's (its write times; the same frame counts on
// every rank). --brightness-csv is refused.
MovieStats WriteBrickMovie(const MpiJob &job, const std::vector<Scene> &plan,
                           RankBrickProvider &bricks, RankMarcher &marcher,
                           const MovieOutput &output, const RenderOptions &options,
                           const MovieProgressFn &progress = {});

}  // namespace fluoray::cluster
