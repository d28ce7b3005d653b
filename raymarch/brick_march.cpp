#include "raymarch/brick_march.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/brick_layout.h"
#include "core/error.h"
#include "core/parallel.h"
#include "raymarch/primary_raster.h"
#include "raymarch/ray_setup.h"
#include "raymarch/render.h"

namespace fluoray {

namespace {

ROI Intersect(const ROI &a, const ROI &b) {
    return ROI{std::max(a.x0, b.x0), std::min(a.x1, b.x1), std::max(a.y0, b.y0),
               std::min(a.y1, b.y1)};
}

bool EmptyRoi(const ROI &r) {
    return r.x1 <= r.x0 || r.y1 <= r.y0;
}

// `rect` within `limit` (an empty limit: no limit).
ROI Limited(const ROI &rect, const ROI &limit) {
    return limit.All() ? rect : Intersect(rect, limit);
}

void CheckBrick(const Volume &volumeShape, const Volume &stored, const VoxelBox &owned,
                const VoxelBox &storedBox) {
    const glm::ivec3 size = volumeShape.size;
    if (owned.Empty() || !WholeBox(size).Contains(owned))
        throw Error("bricked march: brick " + BoxText(owned) + " is not inside the volume " +
                    BoxText(WholeBox(size)));
    if (!storedBox.Contains(WithGhost(owned, size)) || !WholeBox(size).Contains(storedBox))
        throw Error("bricked march: the stored box " + BoxText(storedBox) +
                    " does not hold brick " + BoxText(owned) + " with its ghost voxels");
    if (stored.size != storedBox.Size() || stored.type != volumeShape.type ||
        stored.bytes.size() < stored.VoxelCount() * VoxelBytes(stored.type))
        throw Error("bricked march: the voxels given for " + BoxText(storedBox) + " are not a " +
                    VoxelTypeName(volumeShape.type) + " volume of its size");
}

// Whether the brick can own a sample of any ray: its box (with a voxel's margin for the
// rounding of sample positions) meets the clip box and the image.
bool BrickSeen(const MarchContext &ctx, const VoxelBox &owned) {
    const glm::vec3 s = ctx.spacing;
    const glm::vec3 lo = (glm::vec3(owned.lo) - 1.0f) * s, hi = (glm::vec3(owned.hi) + 1.0f) * s;
    for (int a = 0; a < 3; ++a)
        if (hi[a] < ctx.worldClip.lo[a] || lo[a] > ctx.worldClip.hi[a]) return false;
    return !EmptyRoi(
        BrickPixels(ctx.camera, owned, ctx.volume->size, glm::dvec3(ctx.volume->spacing)));
}

template <typename T>
void MarchBrickTyped(const MarchContext &full, const Volume &stored, const VoxelBox &owned,
                     const VoxelBox &storedBox, RayStateImage *state, BrickStart start,
                     const ROI &limit) {
    const glm::ivec3 size = full.volume->size;
    const VoxelGrid<T> grid(stored, storedBox.lo, size);
    const OwnedRegion region = OwnedRegionOf(owned, size);
    const Camera &camera = full.camera;
    const ROI rect =
        Limited(BrickPixels(camera, owned, size, glm::dvec3(full.volume->spacing)), limit);
    const bool dvr = full.settings.mode == RenderMode::Dvr;
    ParallelForTiles(camera.width, camera.height, kTileSize, [&](ROI tile) {
        const ROI t = Intersect(tile, rect);
        for (int y = t.y0; y < t.y1; ++y)
            for (int x = t.x0; x < t.x1; ++x) {
                const size_t i = size_t(x) + size_t(camera.width) * size_t(y);
                RayState &s = state->rays[i];
                if (s.done) continue;
                const Ray ray = camera.GenerateRay(x + 0.5, y + 0.5);
                const RaySetup r = SetupRay(ray, full);
                int jb, je;
                if (!r.hit || !OwnedSamples(r, region, s.next, start, &jb, &je)) continue;
                const SurfaceHits *h = state->Hits(i);
                if (dvr)
                    MarchDvr(ray, full, r, grid, h, jb, je, &s);
                else
                    MarchMip(full, r, grid, h, jb, je, &s);
                s.next = je;
            }
    });
}

void WritePixel(const PixelResult &px, size_t i, ChannelImage *out) {
    float *p = &out->image.rgba[i * 4];
    p[0] = px.rgba.r, p[1] = px.rgba.g, p[2] = px.rgba.b, p[3] = px.rgba.a;
    out->image.depth[i] = px.depth;
    if (out->HasMipData()) {
        out->maxValue[i] = px.maxValue;
        out->attribute[i] = px.attribute;
    }
    if (!out->surfaceDepth.empty()) out->surfaceDepth[i] = px.surfaceDepth;
}

}  // namespace

RayStateImage StartRays(const Camera &camera, const SurfaceLayer &layer) {
    RayStateImage st;
    st.width = camera.width, st.height = camera.height;
    st.rays.assign(size_t(camera.width) * size_t(camera.height), RayState{});
    if (!layer.Active()) return st;
    // The hits the whole-volume march composites (surface_render.h): orthographic pixel
    // rays from one raster of the frame, else traced tile by tile.
    std::unique_ptr<PrimaryRaster> raster;
    const SurfaceLayer surfaces = WithRaster(layer, camera, &raster);
    st.hits.resize(st.rays.size());
    ParallelForTiles(camera.width, camera.height, kTileSize, [&](ROI tile) {
        std::vector<SurfaceHits> hits;
        TraceTile(surfaces, camera, tile, &hits);
        for (int y = tile.y0; y < tile.y1; ++y)
            for (int x = tile.x0; x < tile.x1; ++x)
                st.hits[size_t(x) + size_t(camera.width) * size_t(y)] =
                    std::move(hits[size_t(y - tile.y0) * tile.Width() + (x - tile.x0)]);
    });
    return st;
}

OwnedRegion OwnedRegionOf(const VoxelBox &owned, glm::ivec3 size) {
    OwnedRegion r;
    for (int a = 0; a < 3; ++a) {
        r.lo[a] = owned.lo[a] <= 0 ? -kInfinity : float(owned.lo[a]) - 0.5f;
        r.hi[a] = owned.hi[a] >= size[a] ? kInfinity : float(owned.hi[a]) - 0.5f;
    }
    return r;
}

bool OwnedSamples(const RaySetup &r, const OwnedRegion &region, int from, BrickStart start,
                  int *jBegin, int *jEnd) {
    // The position of sample j exactly as the marchers compute it (sample_march.h).
    auto owned = [&](int j) {
        float t = r.t0 + (float(j) + 0.5f) * r.dt;
        return region.Contains(r.oIndex + t * r.dIndex);
    };
    if (from >= r.samples) return false;
    int jb = from;
    if (!owned(jb)) {
        if (start == BrickStart::Continue) return false;
        // The ray's interval in the region (in double), as a first guess at the sample
        // range, then the exact positions decide. Sample positions are monotone along
        // each axis, so the owned samples are one run.
        double tIn = -1e300, tOut = 1e300;
        for (int a = 0; a < 3; ++a) {
            const double o = r.oIndex[a], d = r.dIndex[a];
            if (d == 0.0) {
                if (!(o >= region.lo[a] && o < region.hi[a])) return false;
                continue;
            }
            double ta = (double(region.lo[a]) - o) / d, tb = (double(region.hi[a]) - o) / d;
            if (ta > tb) std::swap(ta, tb);
            tIn = std::max(tIn, ta), tOut = std::min(tOut, tb);
        }
        const double jIn = std::floor((tIn - r.t0) / r.dt - 0.5) - 2.0;
        const double jOut = std::ceil((tOut - r.t0) / r.dt - 0.5) + 2.0;
        const int first = int(std::clamp(jIn, double(from), double(r.samples)));
        const int last = int(std::clamp(jOut, double(from), double(r.samples - 1)));
        jb = -1;
        for (int j = first; j <= last; ++j)
            if (owned(j)) {
                jb = j;
                break;
            }
        if (jb < 0) return false;
        while (jb > from && owned(jb - 1)) --jb;
    }
    int je = jb + 1;
    while (je < r.samples && owned(je)) ++je;
    *jBegin = jb, *jEnd = je;
    return true;
}

ROI BrickPixels(const Camera &camera, const VoxelBox &owned, glm::ivec3 volumeSize,
                glm::dvec3 spacing) {
    const ROI all{0, camera.width, 0, camera.height};
    (void)volumeSize;
    // The box with a voxel's margin: the rounding of sample positions near its faces.
    const glm::dvec3 lo = (glm::dvec3(owned.lo) - 1.0) * spacing;
    const glm::dvec3 hi = (glm::dvec3(owned.hi) + 1.0) * spacing;
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    for (int c = 0; c < 8; ++c) {
        const glm::dvec3 p((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z);
        const glm::dvec3 d = p - camera.position;
        double sx = glm::dot(d, camera.right), sy = glm::dot(d, camera.down);
        if (camera.projection == Projection::Perspective) {
            const double z = glm::dot(d, camera.forward);
            // A corner beside or behind the eye: the projection is unbounded.
            if (!(z > 1e-6 * glm::length(d))) return all;
            sx /= z, sy /= z;
        }
        // GenerateRay inverted: pixel position px with sx = (2·px/width − 1)·halfWidth.
        const double px = (sx / camera.HalfWidth() + 1.0) * 0.5 * camera.width;
        const double py = (sy / camera.halfHeight + 1.0) * 0.5 * camera.height;
        x0 = std::min(x0, px), x1 = std::max(x1, px), y0 = std::min(y0, py), y1 = std::max(y1, py);
    }
    auto clampTo = [](double v, int n) { return int(std::clamp(v, 0.0, double(n))); };
    ROI r{clampTo(std::floor(x0) - 1.0, camera.width), clampTo(std::ceil(x1) + 1.0, camera.width),
          clampTo(std::floor(y0) - 1.0, camera.height),
          clampTo(std::ceil(y1) + 1.0, camera.height)};
    return r;
}

void MarchBrick(const MarchContext &full, const Volume &stored, const VoxelBox &owned,
                const VoxelBox &storedBox, RayStateImage *state, BrickStart start,
                const ROI &limit) {
    CheckBrick(*full.volume, stored, owned, storedBox);
    switch (stored.type) {
        case VoxelType::U8:
            return MarchBrickTyped<uint8_t>(full, stored, owned, storedBox, state, start, limit);
        case VoxelType::U16:
            return MarchBrickTyped<uint16_t>(full, stored, owned, storedBox, state, start, limit);
        case VoxelType::F32:
            return MarchBrickTyped<float>(full, stored, owned, storedBox, state, start, limit);
    }
}

void MarchBrickGroup(const std::vector<MarchContext> &full,
                     const std::vector<const Volume *> &stored, const VoxelBox &owned,
                     const VoxelBox &storedBox, RayStateImage *state, BrickStart start,
                     const ROI &limit) {
    if (full.empty() || stored.size() != full.size())
        throw Error("bricked depth group: " + std::to_string(stored.size()) + " bricks for " +
                    std::to_string(full.size()) + " channels");
    std::vector<VoxelSource> sources(full.size());
    for (size_t c = 0; c < full.size(); ++c) {
        CheckBrick(*full[c].volume, *stored[c], owned, storedBox);
        sources[c] = {stored[c], storedBox.lo};
    }
    const MarchContext &c0 = full[0];
    const glm::ivec3 size = c0.volume->size;
    const OwnedRegion region = OwnedRegionOf(owned, size);
    const Camera &camera = c0.camera;
    const ROI rect =
        Limited(BrickPixels(camera, owned, size, glm::dvec3(c0.volume->spacing)), limit);
    ParallelForTiles(camera.width, camera.height, kTileSize, [&](ROI tile) {
        const ROI t = Intersect(tile, rect);
        for (int y = t.y0; y < t.y1; ++y)
            for (int x = t.x0; x < t.x1; ++x) {
                const size_t i = size_t(x) + size_t(camera.width) * size_t(y);
                RayState &s = state->rays[i];
                if (s.done) continue;
                const Ray ray = camera.GenerateRay(x + 0.5, y + 0.5);
                const RaySetup r = SetupRay(ray, c0);
                int jb, je;
                if (!r.hit || !OwnedSamples(r, region, s.next, start, &jb, &je)) continue;
                MarchGroup(ray, full, sources.data(), r, state->Hits(i), jb, je, &s);
                s.next = je;
            }
    });
}

std::vector<MarchContext> CommitBrickGroup(const std::vector<DepthGroupChannel> &channels,
                                           const Camera &camera) {
    std::vector<MarchContext> ctx = CommitDepthGroup(channels, camera);
    bool surface = false;
    for (const MarchContext &c : ctx) surface = surface || c.settings.surfaceDepth;
    if (surface)
        for (MarchContext &c : ctx) c.settings.surfaceDepth = true;
    return ctx;
}

ChannelImage FinishRays(const MarchContext &full, const RayStateImage &state) {
    const Camera &camera = full.camera;
    const bool dvr = full.settings.mode == RenderMode::Dvr;
    ChannelImage out(camera.width, camera.height, !dvr);
    if (full.settings.surfaceDepth || !dvr)
        out.surfaceDepth.assign(out.image.PixelCount(), kInfinity);
    out.depthNear = full.depthNear;
    out.depthFar = full.depthFar;
    out.orthographic = camera.projection == Projection::Orthographic;
    ParallelForTiles(camera.width, camera.height, kTileSize, [&](ROI tile) {
        for (int y = tile.y0; y < tile.y1; ++y)
            for (int x = tile.x0; x < tile.x1; ++x) {
                const size_t i = out.image.Index(x, y);
                const Ray ray = camera.GenerateRay(x + 0.5, y + 0.5);
                const RaySetup r = SetupRay(ray, full);
                const SurfaceHits *h = state.Hits(i);
                WritePixel(!r.hit ? MissedRay(full, h)
                           : dvr  ? FinishDvr(full, h, state.rays[i])
                                  : FinishMip(full, r, h, state.rays[i]),
                           i, &out);
            }
    });
    return out;
}

ChannelImage FinishGroupRays(const std::vector<MarchContext> &full, const RayStateImage &state) {
    const MarchContext &c0 = full[0];
    const Camera &camera = c0.camera;
    const bool mip = c0.settings.mode != RenderMode::Dvr;
    ChannelImage out(camera.width, camera.height, mip);
    if (c0.settings.surfaceDepth) out.surfaceDepth.assign(out.image.PixelCount(), kInfinity);
    out.depthNear = c0.depthNear;
    out.depthFar = c0.depthFar;
    out.orthographic = camera.projection == Projection::Orthographic;
    ParallelForTiles(camera.width, camera.height, kTileSize, [&](ROI tile) {
        for (int y = tile.y0; y < tile.y1; ++y)
            for (int x = tile.x0; x < tile.x1; ++x) {
                const size_t i = out.image.Index(x, y);
                const Ray ray = camera.GenerateRay(x + 0.5, y + 0.5);
                const RaySetup r = SetupRay(ray, c0);
                const SurfaceHits *h = state.Hits(i);
                PixelResult px = !r.hit ? MissedRay(c0, h) : FinishGroup(full, h, state.rays[i]);
                px.attribute = 0.0f;  // groups carry no colour-map attribute
                WritePixel(px, i, &out);
            }
    });
    return out;
}

ChannelImage MarchBrickImage(const MarchContext &full, const Volume &stored, const VoxelBox &owned,
                             const VoxelBox &storedBox) {
    RayStateImage state = StartRays(full.camera);
    MarchBrick(full, stored, owned, storedBox, &state, BrickStart::Empty);
    return FinishRays(full, state);
}

ChannelImage CompositeBricks(const std::vector<const ChannelImage *> &images, bool mip) {
    if (images.empty()) throw Error("CompositeBricks: no images");
    const ChannelImage &first = *images[0];
    ChannelImage out(first.image.width, first.image.height, mip);
    out.depthNear = first.depthNear, out.depthFar = first.depthFar;
    out.orthographic = first.orthographic;
    if (!first.surfaceDepth.empty()) out.surfaceDepth.assign(out.image.PixelCount(), kInfinity);
    for (const ChannelImage *img : images) {
        if (img->image.width != out.image.width || img->image.height != out.image.height)
            throw Error("CompositeBricks: images of different sizes");
        for (size_t i = 0; i < out.image.PixelCount(); ++i) {
            float *o = &out.image.rgba[i * 4];
            const float *c = &img->image.rgba[i * 4];
            if (mip) {
                for (int k = 0; k < 4; ++k) o[k] = std::max(o[k], c[k]);
                if (img->HasMipData() && img->maxValue[i] > out.maxValue[i]) {
                    out.maxValue[i] = img->maxValue[i];
                    out.attribute[i] = img->attribute[i];
                    out.image.depth[i] = img->image.depth[i];
                }
            } else {
                const float transmit = 1.0f - o[3];
                for (int k = 0; k < 4; ++k) o[k] += transmit * c[k];
                if (out.image.depth[i] == kInfinity) out.image.depth[i] = img->image.depth[i];
            }
            if (!out.surfaceDepth.empty() && !img->surfaceDepth.empty() &&
                out.surfaceDepth[i] == kInfinity)
                out.surfaceDepth[i] = img->surfaceDepth[i];
        }
    }
    return out;
}

ChannelImage RenderChannelBricked(const VolumeHeader &header, const TransferFunction &tf,
                                  const MarchSettings &settings, const Camera &camera,
                                  const std::vector<VoxelBox> &bricks, const BrickFetch &fetch,
                                  const SurfaceLayer &surfaces) {
    const Volume shape = ShapeOnly(header);
    const MarchContext ctx = CommitMarch(shape, tf, settings, camera);
    RayStateImage state = StartRays(camera, surfaces);
    for (int i : VisibilityOrder(bricks, camera, header.spacing)) {
        if (!BrickSeen(ctx, bricks[size_t(i)])) continue;
        const std::shared_ptr<const Volume> v = fetch(size_t(i));
        MarchBrick(ctx, *v, bricks[size_t(i)], WithGhost(bricks[size_t(i)], header.size), &state);
    }
    return FinishRays(ctx, state);
}

ChannelImage RenderDepthGroupBricked(const std::vector<DepthGroupChannel> &channels,
                                     const Camera &camera, const std::vector<VoxelBox> &bricks,
                                     const GroupBrickFetch &fetch, const SurfaceLayer &surfaces) {
    const std::vector<MarchContext> ctx = CommitBrickGroup(channels, camera);
    RayStateImage state = StartRays(camera, surfaces);
    const glm::ivec3 size = ctx[0].volume->size;
    for (int i : VisibilityOrder(bricks, camera, glm::dvec3(ctx[0].volume->spacing))) {
        if (!BrickSeen(ctx[0], bricks[size_t(i)])) continue;
        std::vector<std::shared_ptr<const Volume>> held;
        std::vector<const Volume *> stored;
        for (size_t c = 0; c < ctx.size(); ++c) {
            held.push_back(fetch(c, size_t(i)));
            stored.push_back(held.back().get());
        }
        MarchBrickGroup(ctx, stored, bricks[size_t(i)], WithGhost(bricks[size_t(i)], size), &state);
    }
    return FinishGroupRays(ctx, state);
}

}  // namespace fluoray
