// The bricked march: a channel (or a depth group) marched brick by brick, each brick
// marching only the samples it owns (core/brick_layout.h) from voxels it stores with
// kBrickGhost ghost voxels around them.
//
// Conventions, stated once:
// - Every ray keeps the sample grid of the whole-volume march (ray_setup.h: SetupRay with
//   the whole volume's MarchContext), so the samples sit at the same positions to the
//   bit; a sample is marched by the brick whose owned region holds its computed
//   position, reading the same voxels with the same weights (VoxelGrid of a brick,
//   sampler.h). No sample is lost or doubled, and faces leave no seam.
// - Out of core (one process): the bricks are marched in VisibilityOrder with each ray's
//   state (RayState, sample_march.h) carried from brick to brick; every ray then marches
//   its samples in increasing order, so FinishRays gives RenderChannel's image bit for bit.
// - MPI: each rank marches its brick from an empty state (BrickStart::Empty) and hands
//   MarchBrickImage's premultiplied RGBA (and depth, and the MIP maximum) to the
//   compositor: DVR composites "over" in visibility order (equal to the one-process image
//   to float rounding, when early termination is off: earlyTermination > 1), MIP by
//   maximum (exact). CompositeBricks is that composite on one process, for tests.
// - The full MarchContext is committed from the volume's header (ShapeOnly in
//   core/brick_source.h): the value range must be the whole volume's.
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "core/brick_source.h"
#include "core/camera.h"
#include "core/image.h"
#include "core/voxel_box.h"
#include "raymarch/depth_group.h"
#include "raymarch/embree_scene.h"
#include "raymarch/integrator.h"
#include "raymarch/sample_march.h"

namespace fluoray {

// The state of every pixel's ray (pixel (x, y) at x + width·y) for one march.
struct RayStateImage {
    int width = 0, height = 0;
    std::vector<RayState> rays;
    // Meshes: each pixel's surface hits, traced once per frame (empty: no meshes).
    std::vector<SurfaceHits> hits;
    const SurfaceHits *Hits(size_t i) const { return hits.empty() ? nullptr : &hits[i]; }
};

// Fresh states for `camera`'s pixels; with active `surfaces`, their hits along each pixel
// ray, traced as the whole-volume march traces them (surface_render.h).
RayStateImage StartRays(const Camera &camera, const SurfaceLayer &surfaces = {});

// The owned region of `owned` in the marchers' float index space: lo − ½ ≤ p < hi − ½,
// unbounded on the faces of the volume of `volumeSize`.
struct OwnedRegion {
    glm::vec3 lo{0.0f}, hi{0.0f};
    bool Contains(glm::vec3 p) const {
        return p.x >= lo.x && p.y >= lo.y && p.z >= lo.z && p.x < hi.x && p.y < hi.y && p.z < hi.z;
    }
};
OwnedRegion OwnedRegionOf(const VoxelBox &owned, glm::ivec3 volumeSize);

enum class BrickStart {
    Continue,  // out of core: each ray continues at its next sample (bricks in visibility order)
    Empty,     // MPI: each ray starts at the first sample the brick owns
};

// The samples [*jBegin, *jEnd) of the ray set up as `r` that `region` owns, none before
// `from`. Continue: the range must start at `from`. Returns false when there is none.
bool OwnedSamples(const RaySetup &r, const OwnedRegion &region, int from, BrickStart start,
                  int *jBegin, int *jEnd);

// The pixels whose rays can reach the owned box (a bounding rectangle of its projection,
// with a margin); the whole image when the camera's eye is near or inside it.
ROI BrickPixels(const Camera &camera, const VoxelBox &owned, glm::ivec3 volumeSize,
                glm::dvec3 spacing);

// Marches the samples `owned` owns of every ray of full.camera, reading `stored` (the
// voxels of storedBox ⊇ WithGhost(owned), of full.volume's type), into *state. `limit`:
// only the pixels of this rectangle (an empty ROI: every pixel), e.g. a strip of rows.
void MarchBrick(const MarchContext &full, const Volume &stored, const VoxelBox &owned,
                const VoxelBox &storedBox, RayStateImage *state,
                BrickStart start = BrickStart::Continue, const ROI &limit = {});

// A depth group's brick: stored[i] holds channel i's voxels of storedBox (contexts from
// CommitBrickGroup).
void MarchBrickGroup(const std::vector<MarchContext> &full,
                     const std::vector<const Volume *> &stored, const VoxelBox &owned,
                     const VoxelBox &storedBox, RayStateImage *state,
                     BrickStart start = BrickStart::Continue, const ROI &limit = {});

// The depth group's contexts as RenderDepthGroup commits them (CommitDepthGroup, and the
// shadow's surface depth asked of every channel when one asks it).
std::vector<MarchContext> CommitBrickGroup(const std::vector<DepthGroupChannel> &channels,
                                           const Camera &camera);

// The image after the last brick, as RenderChannel (or RenderDepthGroup) writes it.
ChannelImage FinishRays(const MarchContext &full, const RayStateImage &state);
ChannelImage FinishGroupRays(const std::vector<MarchContext> &full, const RayStateImage &state);

// MPI: one brick marched alone (BrickStart::Empty) and finished: premultiplied RGBA, the
// depth where its own alpha passes 0.5 (DVR) or of its brightest sample (MIP), and for
// MIP modes maxValue (and the colour-map attribute of the brick's brightest sample).
ChannelImage MarchBrickImage(const MarchContext &full, const Volume &stored, const VoxelBox &owned,
                             const VoxelBox &storedBox);

// The sort-last composite of brick images given front to back: "over" for DVR (depth:
// the nearest finite), per-component maximum for MIP (maxValue, and depth and attribute
// of the image with the larger maxValue, the front one on ties). What IceT's ordered
// blending and max mode compute.
ChannelImage CompositeBricks(const std::vector<const ChannelImage *> &frontToBack, bool mip);

// Out of core: a channel marched brick by brick in visibility order. fetch(i) returns the
// voxels of WithGhost(bricks[i]) (the caller's cache or source); bricks the camera cannot
// see or the clip box excludes are not fetched. `header` must carry the volume's range.
using BrickFetch = std::function<std::shared_ptr<const Volume>(size_t brick)>;
ChannelImage RenderChannelBricked(const VolumeHeader &header, const TransferFunction &tf,
                                  const MarchSettings &settings, const Camera &camera,
                                  const std::vector<VoxelBox> &bricks, const BrickFetch &fetch,
                                  const SurfaceLayer &surfaces = {});

// A depth group out of core: channels[i].volume is a ShapeOnly volume of channel i's
// header; fetch(c, i) returns channel c's voxels of WithGhost(bricks[i]).
using GroupBrickFetch = std::function<std::shared_ptr<const Volume>(size_t channel, size_t brick)>;
ChannelImage RenderDepthGroupBricked(const std::vector<DepthGroupChannel> &channels,
                                     const Camera &camera, const std::vector<VoxelBox> &bricks,
                                     const GroupBrickFetch &fetch,
                                     const SurfaceLayer &surfaces = {});

}  // namespace fluoray
