// The marches of a frame split over the ranks of an MPI job (render/channel_marcher.h):
// the volume cut into one brick per rank (SplitKd, core/brick_layout.h), each rank
// marching the samples its brick owns on the single-process sample grid (the bricked
// march, raymarch/brick_march.h), so brick faces leave no seam and no sample is doubled.
// The renderer's 2D passes then run on the combined image; only rank 0's is kept.
//
// How the ranks' marches are combined, by what the march needs:
// - DVR, depth groups in DVR, and any march with meshes: the rays' states relayed through
//   the ranks in the camera's visibility order of the bricks (ray_relay.h). Exact: the
//   single-process image bit for bit, with early ray termination at alpha 0.999, the
//   depth where alpha passes ½ and the meshes' hits in depth order with the samples
//   (every rank traces the meshes itself; the rank owning the first sample behind a hit
//   composites it).
// - MIP and colour-mapped MIP without meshes: every rank marches its brick at once, from
//   an empty state, and IceT composites the images (composite_channel.h): exact.
// - DvrComposite::IceT (for measurement): DVR marched at once from empty states and
//   composited by IceT's ordered "over", early termination off (a rank cannot know the
//   alpha in front of its brick): within 1e-5 of one process only where no ray reaches
//   alpha 0.999, and the depth output is the nearest brick's own; meshes refused.
//
// Every rank runs the same frame and so makes the same marches in the same order: the
// relays and composites meet. A rank whose brick cannot be had or whose march fails (out
// of memory) reports it at a collective status check (MpiJob::CheckAll), so every rank
// ends with its message.
#pragma once

#include <memory>

#include "cluster/icet_compositor.h"
#include "cluster/mpi_job.h"
#include "core/voxel_box.h"
#include "render/channel_marcher.h"

namespace fluoray::cluster {

// The voxels a rank holds of a volume, and where they lie in it.
struct StoredVoxels {
    const Volume *voxels = nullptr;
    VoxelBox box;  // voxels->size == box.Size()
};

// Where a rank's voxels come from: given the volume the renderer holds (from the rank's
// VolumeProvider), voxels that cover `needed` (the rank's brick with its ghosts). The
// default is the volume itself, whole (every rank holding the whole volume);
// RankBrickProvider (brick_provider.h) holds only the brick.
class RankVoxels {
  public:
    virtual ~RankVoxels() = default;
    virtual StoredVoxels Stored(const Volume &volume, const VoxelBox &needed);
};

enum class DvrComposite {
    Relay,  // exact (ray_relay.h)
    IceT,   // IceT's ordered "over" of images marched at once, early termination off
};

class RankMarcher : public ChannelMarcher {
  public:
    // Collective (an IceT context over the job). `voxels` null: the default RankVoxels.
    explicit RankMarcher(const MpiJob &job, std::shared_ptr<RankVoxels> voxels = {},
                         DvrComposite dvr = DvrComposite::Relay);

    ChannelImage March(const Volume &volume, const TransferFunction &tf,
                       const MarchSettings &settings, const Camera &camera,
                       const SurfaceLayer &surfaces) override;
    ChannelImage MarchDepthGroup(const std::vector<DepthGroupChannel> &channels,
                                 const Camera &camera, const SurfaceLayer &surfaces) override;

    IceTCompositor &Compositor() { return icet_; }

  private:
    // Whether a march is relayed (exact) rather than marched at once and composited.
    bool Relayed(bool mip, const SurfaceLayer &surfaces) const;

    const MpiJob &job_;
    IceTCompositor icet_;
    std::shared_ptr<RankVoxels> voxels_;
    DvrComposite dvr_;
};

}  // namespace fluoray::cluster
