#include "cluster/rank_marcher.h"

#include <algorithm>
#include <new>

#include "cluster/composite_channel.h"
#include "cluster/ray_relay.h"
#include "core/brick_layout.h"
#include "core/error.h"
#include "raymarch/brick_march.h"
#include "raymarch/depth_group.h"

namespace fluoray::cluster {

namespace {

// This rank's owned brick of a volume, and the ranks front to back for the camera.
struct RankBrick {
    VoxelBox owned;
    std::vector<int> order;
};

RankBrick BrickOf(const MpiJob &job, const Volume &volume, const Camera &camera) {
    const std::vector<VoxelBox> bricks = SplitKd(volume.size, job.Size());
    return {bricks[size_t(job.Rank())], VisibilityOrder(bricks, camera, volume.spacing)};
}

bool IsMip(RenderMode mode) {
    return mode != RenderMode::Dvr;
}

// Runs `march` and meets the other ranks: every rank learns whether any failed.
template <typename F>
ChannelImage Checked(const MpiJob &job, F march) {
    ChannelImage img;
    std::string error;
    try {
        img = march();
    } catch (const std::bad_alloc &) {
        error = "out of memory marching its brick";
    } catch (const Error &e) {
        error = e.what();
    }
    job.CheckAll(error);
    return img;
}

}  // namespace

StoredVoxels RankVoxels::Stored(const Volume &volume, const VoxelBox &) {
    if (volume.bytes.size() < volume.VoxelCount() * VoxelBytes(volume.type))
        throw Error("MPI: a volume without voxels and no brick for it");
    return {&volume, WholeBox(volume.size)};
}

RankMarcher::RankMarcher(const MpiJob &job, std::shared_ptr<RankVoxels> voxels, DvrComposite dvr)
    : job_(job), icet_(job), voxels_(voxels ? voxels : std::make_shared<RankVoxels>()), dvr_(dvr) {}

namespace {

void RefuseMeshes(const SurfaceLayer &surfaces) {
    if (surfaces.Active())
        throw Error(
            "--mesh: meshes are not composited by IceT's over across MPI ranks; use the relay "
            "(DvrComposite::Relay)");
}

// What a rank other than 0 returns from a relayed march: an empty image of the kind and
// size rank 0 returns (its 2D passes run on it and are thrown away).
ChannelImage EmptyLike(const MarchContext &c, bool mip) {
    const Camera &camera = c.camera;
    ChannelImage out(camera.width, camera.height, mip);
    if (c.settings.surfaceDepth || mip) out.surfaceDepth.assign(out.image.PixelCount(), kInfinity);
    out.depthNear = c.depthNear;
    out.depthFar = c.depthFar;
    out.orthographic = camera.projection == Projection::Orthographic;
    return out;
}

}  // namespace

bool RankMarcher::Relayed(bool mip, const SurfaceLayer &surfaces) const {
    if (surfaces.Active()) return true;
    return !mip && dvr_ == DvrComposite::Relay;
}

ChannelImage RankMarcher::March(const Volume &volume, const TransferFunction &tf,
                                const MarchSettings &settingsIn, const Camera &camera,
                                const SurfaceLayer &surfaces) {
    const RankBrick brick = BrickOf(job_, volume, camera);
    const bool mip = IsMip(settingsIn.mode);
    MarchSettings settings = settingsIn;
    if (!Relayed(mip, surfaces)) {
        RefuseMeshes(surfaces);
        settings.earlyTermination = 2.0f;  // marched at once: see rank_marcher.h
    }
    // The whole volume's march set-up (a shape without voxels is enough).
    const MarchContext whole = CommitMarch(volume, tf, settings, camera);
    if (!Relayed(mip, surfaces)) {
        ChannelImage mine = Checked(job_, [&] {
            const StoredVoxels stored =
                voxels_->Stored(volume, WithGhost(brick.owned, volume.size));
            return MarchBrickImage(whole, *stored.voxels, brick.owned, stored.box);
        });
        return CompositeChannel(job_, icet_, mine, brick.order, mip);
    }
    StoredVoxels stored;
    Checked(job_, [&] {
        stored = voxels_->Stored(volume, WithGhost(brick.owned, volume.size));
        return ChannelImage{};
    });
    RayStateImage state = StartRays(camera, surfaces);  // each rank traces the meshes
    std::string error;
    RelayRays(
        job_, brick.order, &state,
        [&](const ROI &rows) {
            MarchBrick(whole, *stored.voxels, brick.owned, stored.box, &state, BrickStart::Continue,
                       rows);
        },
        &error);
    job_.CheckAll(error);
    return job_.Rank() == 0 ? FinishRays(whole, state) : EmptyLike(whole, mip);
}

ChannelImage RankMarcher::MarchDepthGroup(const std::vector<DepthGroupChannel> &channels,
                                          const Camera &camera, const SurfaceLayer &surfaces) {
    if (channels.empty()) throw Error("depth group: no channels");
    const Volume &first = *channels[0].volume;
    const RankBrick brick = BrickOf(job_, first, camera);
    const bool mip = IsMip(channels[0].settings.mode);
    const bool relayed = Relayed(mip, surfaces);
    std::vector<DepthGroupChannel> group = channels;
    if (!relayed) {
        RefuseMeshes(surfaces);
        for (DepthGroupChannel &c : group) c.settings.earlyTermination = 2.0f;
    }
    const std::vector<MarchContext> whole = CommitBrickGroup(group, camera);
    std::vector<const Volume *> stored;
    VoxelBox box;
    auto fetch = [&] {
        const VoxelBox needed = WithGhost(brick.owned, first.size);
        for (const DepthGroupChannel &c : group) {
            const StoredVoxels s = voxels_->Stored(*c.volume, needed);
            if (!stored.empty() && !(s.box == box))
                throw Error("depth group: the channels' bricks differ");
            stored.push_back(s.voxels);
            box = s.box;
        }
    };
    if (!relayed) {
        ChannelImage mine = Checked(job_, [&] {
            fetch();
            RayStateImage state = StartRays(camera);
            MarchBrickGroup(whole, stored, brick.owned, box, &state, BrickStart::Empty);
            return FinishGroupRays(whole, state);
        });
        return CompositeChannel(job_, icet_, mine, brick.order, mip);
    }
    Checked(job_, [&] {
        fetch();
        return ChannelImage{};
    });
    RayStateImage state = StartRays(camera, surfaces);
    std::string error;
    RelayRays(
        job_, brick.order, &state,
        [&](const ROI &rows) {
            MarchBrickGroup(whole, stored, brick.owned, box, &state, BrickStart::Continue, rows);
        },
        &error);
    job_.CheckAll(error);
    if (job_.Rank() != 0) {
        ChannelImage out = EmptyLike(whole[0], mip);
        if (!whole[0].settings.surfaceDepth) out.surfaceDepth.clear();
        return out;
    }
    return FinishGroupRays(whole, state);
}

}  // namespace fluoray::cluster
