// The exact composite of a frame's marches across ranks: every pixel's ray state
// (raymarch/sample_march.h, RayState) relayed from rank to rank in the camera's
// visibility order of the bricks, each rank continuing every ray with the samples its
// brick owns (BrickStart::Continue), as the out-of-core march carries it from brick to
// brick in one process. Each ray therefore marches its samples in increasing order from
// the state one process would hold there: the image is the single-process image bit for
// bit, early ray termination, the depth where alpha passes ½, and mesh hits (each rank
// traces the meshes itself; a hit is composited by the rank that owns the first sample
// behind it) included. A ray that front ranks made opaque costs the ranks behind nothing.
//
// The image is cut into strips of rows, relayed one after the other, so the ranks march
// in a pipeline: rank k marches strip s while rank k + 1 marches strip s − 1. Strips go
// by blocking sends (taken by the rank behind when it is ready for them), and the last
// rank in the order sends the finished states to rank 0, which posts their receives
// first.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "cluster/mpi_job.h"
#include "core/image.h"
#include "raymarch/brick_march.h"

namespace fluoray::cluster {

// Rows per strip for an image `height` pixels high relayed through `ranks` ranks: whole
// tiles of the marchers, about four strips per rank (pipeline fill ≈ 1/4 of a strip per
// rank), at least one tile row.
int RelayStripRows(int height, int ranks);

// Collective. `frontToBack` lists every rank once, nearest brick first. march(rows)
// continues this rank's brick's samples for the pixels of `rows` in *state. A march that
// throws does not break the relay: the first message goes to *error and the states are
// passed on unmarched (the caller then meets the other ranks in MpiJob::CheckAll). On
// return, rank 0's state->rays are every ray's states after the last brick; the other
// ranks' are partial.
void RelayRays(const MpiJob &job, const std::vector<int> &frontToBack, RayStateImage *state,
               const std::function<void(const ROI &rows)> &march, std::string *error);

}  // namespace fluoray::cluster
