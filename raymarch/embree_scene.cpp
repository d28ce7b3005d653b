#include "raymarch/embree_scene.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>
#include <string>

#include <embree3/rtcore.h>

#include "core/error.h"
#include "core/math.h"
#include "core/target_clones.h"
#include "raymarch/pow_simd.h"

namespace fluoray {

// One mesh as the filter sees it: world-space normals, triangles and per-triangle
// diffuse colour and alpha, plus the look's constants.
struct GeometryData {
    std::vector<glm::vec3> positions;  // world (the raster's copy; Embree keeps its own)
    std::vector<glm::vec3> normals;    // world, unit; empty: use the geometric normal
    std::vector<glm::uvec3> triangles;
    std::vector<glm::vec4> triangleColor;  // Kd, alpha per triangle; empty: `color`
    glm::vec4 color{1.0f};
    float ambient = 0.3f, specular = 0.2f, shininess = 30.0f;
};

struct EmbreeScene::Impl {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::vector<GeometryData> geometries;  // indexed by Embree geomID
    size_t triangles = 0;
    std::mutex errorMutex;
    std::string error;  // first Embree error, if any

    ~Impl() {
        if (scene) rtcReleaseScene(scene);
        if (device) rtcReleaseDevice(device);
    }
};

namespace {

void ErrorCallback(void *user, RTCError code, const char *message) {
    auto *impl = static_cast<EmbreeScene::Impl *>(user);
    std::lock_guard<std::mutex> lock(impl->errorMutex);
    if (impl->error.empty())
        impl->error = "Embree error " + std::to_string(int(code)) + ": " + (message ? message : "");
}

glm::dmat3 RotationDeg(glm::dvec3 deg) {
    auto rx = [](double a) {
        double c = std::cos(a), s = std::sin(a);
        return glm::dmat3(1, 0, 0, 0, c, s, 0, -s, c);  // column-major
    };
    auto ry = [](double a) {
        double c = std::cos(a), s = std::sin(a);
        return glm::dmat3(c, 0, -s, 0, 1, 0, s, 0, c);
    };
    auto rz = [](double a) {
        double c = std::cos(a), s = std::sin(a);
        return glm::dmat3(c, s, 0, -s, c, 0, 0, 0, 1);
    };
    return rx(Radians(deg.x)) * ry(Radians(deg.y)) * rz(Radians(deg.z));
}

// The extended context the filter reads: where to record each ray's crossings.
struct CollectContext {
    RTCIntersectContext base;
    std::vector<MeshCrossing> *lanes;  // lanes[id] for the ray with that id
};

void CollectFilter(const RTCFilterFunctionNArguments *args) {
    const auto *ctx = reinterpret_cast<const CollectContext *>(args->context);
    const unsigned int n = args->N;
    RTCRayN *ray = args->ray;
    RTCHitN *hit = args->hit;
    for (unsigned int i = 0; i < n; ++i) {
        if (args->valid[i] != -1) continue;
        glm::vec3 dir(RTCRayN_dir_x(ray, n, i), RTCRayN_dir_y(ray, n, i), RTCRayN_dir_z(ray, n, i));
        glm::vec3 ng(RTCHitN_Ng_x(hit, n, i), RTCHitN_Ng_y(hit, n, i), RTCHitN_Ng_z(hit, n, i));
        MeshCrossing h{RTCRayN_tfar(ray, n, i),   RTCHitN_geomID(hit, n, i),
                       RTCHitN_primID(hit, n, i), RTCHitN_u(hit, n, i),
                       RTCHitN_v(hit, n, i),      ng};
        // Facing sign, for merging twins: same mesh, same side.
        if (glm::dot(ng, dir) > 0.0f) h.geometry |= 0x80000000u;
        ctx->lanes[RTCRayN_id(ray, n, i)].push_back(h);
        args->valid[i] = 0;  // reject: traversal goes on to the next surface
    }
}

// Shading (core/mesh.h) in two halves, so that the specular powers λ^shininess of many
// hits (a tile's, a packet's) are evaluated by one SIMD call (pow_simd.h: bit for bit the
// scalar PowF, so the colour does not depend on how hits were batched). ShadeHit makes a
// hit's normal and λ and leaves it pending; Finish computes the powers and colours.
struct PendingShading {
    // The first `count` are pending, each with Kd and alpha in rgba until Finish.
    std::vector<SurfaceHit *> hits;
    std::vector<float> lambda, power;
    size_t count = 0;

    // Where ShadeHit puts the next pending hit. A caller makes room for as many hits as it
    // may shade (Room), passes the cursor down, and takes the count back (Take): a local
    // cursor stays in registers, where push_back on these thread-wide vectors loaded and
    // stored their ends for every hit (a fifth of a raster tile's shading).
    struct Cursor {
        SurfaceHit **hit;
        float *lambda;
    };
    Cursor Room(size_t n) {
        if (hits.size() < count + n) hits.resize(count + n), lambda.resize(count + n);
        return {hits.data() + count, lambda.data() + count};
    }
    void Take(const Cursor &c) { count = size_t(c.hit - hits.data()); }

    // Every pending hit's colour: max(λ·Kd + Ks·λ^shininess, Ka), premultiplied by alpha.
    FLUORAY_TARGET_CLONES void Finish(const EmbreeScene::Impl &impl) {
        const size_t n = count;
        power.resize(n);
        // Runs of hits with the same shininess share one call (usually all of them).
        for (size_t i = 0; i < n;) {
            const float e = impl.geometries[hits[i]->geometry].shininess;
            size_t j = i + 1;
            while (j < n && impl.geometries[hits[j]->geometry].shininess == e) ++j;
            PowFArray(&lambda[i], e, &power[i], j - i);
            i = j;
        }
        for (size_t i = 0; i < n; ++i) {
            SurfaceHit &h = *hits[i];
            const GeometryData &g = impl.geometries[h.geometry];
            const glm::vec4 kd = h.rgba;
            const float spec = g.specular * power[i];
            glm::vec3 rgb;
            for (int c = 0; c < 3; ++c)
                rgb[c] = std::max(lambda[i] * kd[c] + spec, g.ambient * kd[c]);
            const float a = kd.a;
            h.rgba = glm::vec4(rgb * a, a);
        }
        count = 0;
    }
};

// Where a crossing's shading normal comes from: made here from the triangle (Embree's
// crossings), or made by the raster already (MeshCrossing::ng).
enum class NormalSource { Triangle, Crossing };

// The first half of one hit's shading: the two-sided headlight's normal and λ = |n·d|,
// into h, pending in `pending` (occludeOnly: no colour, so nothing is left pending).
template <NormalSource source>
FLUORAY_ALWAYS_INLINE inline void ShadeHit(const GeometryData &g, const MeshCrossing &raw,
                                           glm::vec3 dir, bool occludeOnly, SurfaceHit *h,
                                           PendingShading::Cursor *pending) {
    h->t = raw.t;
    h->geometry = raw.geometry & 0x7fffffffu;
    glm::vec3 n = raw.ng;
    if constexpr (source == NormalSource::Triangle) {
        const glm::uvec3 &tri = g.triangles[raw.primitive];
        glm::vec3 geometric = raw.ng;
        if (geometric == glm::vec3(0.0f)) {
            const glm::vec3 p0 = g.positions[tri.x];
            geometric = glm::cross(g.positions[tri.y] - p0, g.positions[tri.z] - p0);
        }
        n = geometric;
        if (!g.normals.empty()) {
            n = InterpolatedNormal(g.normals[tri.x], g.normals[tri.y], g.normals[tri.z], raw.u,
                                   raw.v);
            // Interpolated normals can cancel; the geometric normal stands in.
            if (NormalCancels(n)) n = geometric;
        }
    }
    float len = glm::length(n);
    n = len > 0.0f ? n / len : -dir;
    float cosine = glm::dot(n, dir);
    if (cosine > 0.0f) n = -n;  // turned towards the eye
    h->normal = n;
    const glm::vec4 kd = g.triangleColor.empty() ? g.color : g.triangleColor[raw.primitive];
    if (occludeOnly) {
        h->rgba = glm::vec4(0.0f, 0.0f, 0.0f, kd.a);
        return;
    }
    h->rgba = kd;
    *pending->hit++ = h;
    *pending->lambda++ = std::fabs(cosine);
}

// Sorts the n crossings h (in place), merges the twins of shared edges, then shades what
// is left (shading a twin that the merge drops would be wasted; the colours are made by
// pending->Finish) and fills depths.
// (Always inline, as ShadeHit: into each clone of FinishTile, core/target_clones.h.)
template <NormalSource source>
FLUORAY_ALWAYS_INLINE inline void FinishHits(const EmbreeScene::Impl &impl, const Ray &ray,
                                             const Camera &camera, bool occludeOnly,
                                             MeshCrossing *h, size_t n, SurfaceHits *hits,
                                             PendingShading::Cursor *pending) {
    // Stable insertion sort: lists are short and Embree finds them nearly in order
    // (std::stable_sort would allocate a buffer per ray).
    for (size_t i = 1; i < n; ++i) {
        MeshCrossing x = h[i];
        size_t k = i;
        for (; k > 0 && x.t < h[k - 1].t; --k) h[k] = h[k - 1];
        h[k] = x;
    }
    size_t out = 0;
    for (size_t i = 0; i < n; ++i) {
        bool twin = false;
        for (size_t k = out; k-- > 0;) {
            if (h[i].t - h[k].t > 1e-5f * std::max(1.0f, std::fabs(h[i].t))) break;
            if (h[k].geometry == h[i].geometry) twin = true;
        }
        if (!twin) h[out++] = h[i];
    }
    const float depth0 = camera.Depth(ray.o);
    const float depthPerT = float(glm::dot(glm::dvec3(ray.d), camera.forward));
    hits->hits.resize(out);
    for (size_t i = 0; i < out; ++i) {
        SurfaceHit &s = hits->hits[i];
        ShadeHit<source>(impl.geometries[h[i].geometry & 0x7fffffffu], h[i], ray.d, occludeOnly, &s,
                         pending);
        s.depth = depth0 + s.t * depthPerT;
    }
}

}  // namespace

EmbreeScene::EmbreeScene(const std::vector<Mesh> &meshes) : impl_(std::make_unique<Impl>()) {
    Impl &m = *impl_;
    m.device = rtcNewDevice(nullptr);
    if (!m.device)
        throw Error("Embree: cannot create a device (error " +
                    std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
    rtcSetDeviceErrorFunction(m.device, ErrorCallback, &m);
    m.scene = rtcNewScene(m.device);
    rtcSetSceneFlags(m.scene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(m.scene, RTC_BUILD_QUALITY_MEDIUM);  // no spatial splits

    // 1. World-space copies of every visible mesh.
    std::vector<const Mesh *> visible;
    for (const Mesh &mesh : meshes)
        if (mesh.visible && !mesh.triangles.empty()) visible.push_back(&mesh);
    m.geometries.resize(visible.size());
    for (size_t gi = 0; gi < visible.size(); ++gi) {
        const Mesh &mesh = *visible[gi];
        const MeshTransform &tr = mesh.transform;
        glm::dmat3 rs = RotationDeg(tr.rotateDeg) *
                        glm::dmat3(tr.scale.x, 0, 0, 0, tr.scale.y, 0, 0, 0, tr.scale.z);
        double det = glm::determinant(rs);
        if (!std::isfinite(det) || det == 0.0)
            throw Error("mesh " + mesh.name + ": the transform is singular (a zero scale?)");
        glm::dmat3 normalMatrix = glm::transpose(glm::inverse(rs));
        GeometryData &g = m.geometries[gi];
        g.triangles = mesh.triangles;
        const size_t nv = mesh.positions.size();
        for (const glm::uvec3 &t : mesh.triangles)
            if (t.x >= nv || t.y >= nv || t.z >= nv)
                throw Error("mesh " + mesh.name + ": a triangle indexes past the " +
                            std::to_string(nv) + " vertices");
        const MeshLook &look = mesh.look;
        g.color = glm::vec4(look.color, look.alpha);
        g.ambient = look.ambient, g.specular = look.specular, g.shininess = look.shininess;
        if (look.fileMaterials && mesh.triangleMaterials.size() == mesh.triangles.size()) {
            g.triangleColor.resize(mesh.triangles.size());
            for (size_t t = 0; t < mesh.triangles.size(); ++t) {
                uint32_t mi = mesh.triangleMaterials[t];
                const MeshMaterial mat =
                    mi < mesh.materials.size() ? mesh.materials[mi] : MeshMaterial{};
                g.triangleColor[t] = glm::vec4(mat.diffuse, mat.alpha * look.alpha);
            }
        }
        if (mesh.normals.size() == nv) {
            g.normals.resize(nv);
            for (size_t i = 0; i < nv; ++i) {
                glm::vec3 n = glm::vec3(normalMatrix * glm::dvec3(mesh.normals[i]));
                float len = glm::length(n);
                g.normals[i] = len > 0.0f ? n / len : glm::vec3(0.0f);
            }
        }

        // 2. The Embree geometry: vertices in world space, shared index buffer layout.
        RTCGeometry geom = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
        auto *vb = static_cast<float *>(rtcSetNewGeometryBuffer(
            geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv));
        auto *ib = static_cast<unsigned *>(
            rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                    3 * sizeof(unsigned), mesh.triangles.size()));
        if (!vb || !ib) {
            rtcReleaseGeometry(geom);
            throw Error("mesh " + mesh.name + ": Embree could not allocate its buffers (" +
                        m.error + ")");
        }
        const glm::dvec3 shift = tr.translate + tr.pivot;
        g.positions.resize(nv);
        for (size_t i = 0; i < nv; ++i) {
            glm::dvec3 p = shift + rs * (glm::dvec3(mesh.positions[i]) - tr.pivot);
            if (!std::isfinite(p.x + p.y + p.z)) {
                rtcReleaseGeometry(geom);
                throw Error("mesh " + mesh.name + ": vertex " + std::to_string(i) +
                            " is not finite after the transform");
            }
            vb[3 * i] = float(p.x), vb[3 * i + 1] = float(p.y), vb[3 * i + 2] = float(p.z);
            g.positions[i] = glm::vec3(vb[3 * i], vb[3 * i + 1], vb[3 * i + 2]);
        }
        std::memcpy(ib, mesh.triangles.data(), mesh.triangles.size() * sizeof(glm::uvec3));
        rtcSetGeometryUserData(geom, &g);
        rtcSetGeometryIntersectFilterFunction(geom, CollectFilter);
        rtcCommitGeometry(geom);
        // The scene holds the geometry now; geomID gi indexes `geometries`.
        rtcAttachGeometryByID(m.scene, geom, unsigned(gi));
        rtcReleaseGeometry(geom);
        m.triangles += mesh.triangles.size();
    }

    // 3. Build once.
    rtcCommitScene(m.scene);
    if (!m.error.empty()) throw Error("mesh scene: " + m.error);
}

EmbreeScene::~EmbreeScene() = default;

bool EmbreeScene::Empty() const {
    return impl_->triangles == 0;
}
size_t EmbreeScene::TriangleCount() const {
    return impl_->triangles;
}

void EmbreeScene::Trace(const Ray &ray, const Camera &camera, bool occludeOnly,
                        SurfaceHits *hits) const {
    hits->Clear();
    if (Empty()) return;
    thread_local std::vector<MeshCrossing> raw;
    raw.clear();
    CollectContext ctx;
    rtcInitIntersectContext(&ctx.base);
    ctx.lanes = &raw;
    RTCRayHit rh;
    rh.ray.org_x = ray.o.x, rh.ray.org_y = ray.o.y, rh.ray.org_z = ray.o.z;
    rh.ray.dir_x = ray.d.x, rh.ray.dir_y = ray.d.y, rh.ray.dir_z = ray.d.z;
    rh.ray.tnear = ray.tMin;
    rh.ray.tfar = ray.tMax;
    rh.ray.time = 0.0f;
    rh.ray.mask = 0xffffffffu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(impl_->scene, &ctx.base, &rh);
    thread_local PendingShading pending;
    PendingShading::Cursor cursor = pending.Room(raw.size());
    FinishHits<NormalSource::Triangle>(*impl_, ray, camera, occludeOnly, raw.data(), raw.size(),
                                       hits, &cursor);
    pending.Take(cursor);
    pending.Finish(*impl_);
}

void EmbreeScene::Trace16(const Ray *rays, int count, const Camera &camera, bool occludeOnly,
                          SurfaceHits *hits) const {
    for (int i = 0; i < count; ++i) hits[i].Clear();
    if (Empty() || count <= 0) return;
    count = std::min(count, 16);
    thread_local std::vector<MeshCrossing> raw[16];
    for (int i = 0; i < count; ++i) raw[i].clear();
    CollectContext ctx;
    rtcInitIntersectContext(&ctx.base);
    ctx.base.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;  // a row of primary rays
    ctx.lanes = raw;
    alignas(64) int valid[16];
    alignas(64) RTCRayHit16 rh;
    for (int i = 0; i < 16; ++i) {
        const Ray &r = rays[std::min(i, count - 1)];
        valid[i] = i < count ? -1 : 0;
        rh.ray.org_x[i] = r.o.x, rh.ray.org_y[i] = r.o.y, rh.ray.org_z[i] = r.o.z;
        rh.ray.dir_x[i] = r.d.x, rh.ray.dir_y[i] = r.d.y, rh.ray.dir_z[i] = r.d.z;
        rh.ray.tnear[i] = r.tMin;
        rh.ray.tfar[i] = r.tMax;
        rh.ray.time[i] = 0.0f;
        rh.ray.mask[i] = 0xffffffffu;
        rh.ray.id[i] = unsigned(i);
        rh.ray.flags[i] = 0;
        rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect16(valid, impl_->scene, &ctx.base, &rh);
    thread_local PendingShading pending;
    size_t crossings = 0;
    for (int i = 0; i < count; ++i) crossings += raw[i].size();
    PendingShading::Cursor cursor = pending.Room(crossings);
    for (int i = 0; i < count; ++i)
        FinishHits<NormalSource::Triangle>(*impl_, rays[i], camera, occludeOnly, raw[i].data(),
                                           raw[i].size(), &hits[i], &cursor);
    pending.Take(cursor);
    pending.Finish(*impl_);
}

std::unique_ptr<PrimaryRaster> EmbreeScene::Rasterize(const Camera &camera) const {
    if (Empty() || !PrimaryRaster::Supports(camera)) return nullptr;
    std::vector<RasterMesh> meshes;
    for (const GeometryData &g : impl_->geometries)
        meshes.push_back(RasterMesh{g.positions.data(),
                                    g.normals.empty() ? nullptr : g.normals.data(),
                                    g.positions.size(), g.triangles.data(), g.triangles.size()});
    auto raster = std::make_unique<PrimaryRaster>(meshes, camera);
    if (!raster->Valid()) return nullptr;
    return raster;
}

FLUORAY_TARGET_CLONES void EmbreeScene::FinishTile(const PrimaryRaster &raster,
                                                   const Camera &camera, ROI tile, bool occludeOnly,
                                                   std::vector<SurfaceHits> *hits) const {
    const int w = tile.Width();
    thread_local TileCrossings crossings;
    thread_local PendingShading pending;
    thread_local std::vector<glm::dvec3> columnOrigins;
    raster.Crossings(tile, &crossings);
    size_t total = 0;
    for (size_t i = 0; i < size_t(w) * size_t(tile.Height()); ++i) total += crossings.Count(i);
    PendingShading::Cursor cursor = pending.Room(total);
    // The pixel rays, as Camera::GenerateRay makes them for an orthographic camera (the
    // raster's only kind): origin position + right·sx + down·sy, summed in that order,
    // with position + right·sx made once per column and down·sy once per row instead of
    // per pixel (the same double operations, so the same float origins; three divisions
    // per pixel saved).
    const double halfWidth = camera.HalfWidth();
    columnOrigins.resize(size_t(w));
    for (int x = tile.x0; x < tile.x1; ++x) {
        const double sx = (2.0 * (x + 0.5) / camera.width - 1.0) * halfWidth;
        columnOrigins[size_t(x - tile.x0)] = camera.position + camera.right * sx;
    }
    Ray ray;
    ray.d = glm::vec3(camera.forward);
    for (int y = tile.y0; y < tile.y1; ++y) {
        const double sy = (2.0 * (y + 0.5) / camera.height - 1.0) * camera.halfHeight;
        const glm::dvec3 rowOffset = camera.down * sy;
        for (int x = tile.x0; x < tile.x1; ++x) {
            const size_t i = size_t(y - tile.y0) * w + size_t(x - tile.x0);
            SurfaceHits &out = (*hits)[i];
            out.Clear();
            const size_t n = crossings.Count(i);
            if (n == 0) continue;
            ray.o = glm::vec3(columnOrigins[size_t(x - tile.x0)] + rowOffset);
            FinishHits<NormalSource::Crossing>(*impl_, ray, camera, occludeOnly, crossings.At(i), n,
                                               &out, &cursor);
        }
    }
    pending.Take(cursor);
    pending.Finish(*impl_);
}

SurfaceLayer WithRaster(const SurfaceLayer &layer, const Camera &camera,
                        std::unique_ptr<PrimaryRaster> *made) {
    if (!layer.Active() || (layer.raster && layer.raster->Matches(camera))) return layer;
    *made = layer.scene->Rasterize(camera);
    SurfaceLayer out = layer;
    out.raster = made->get();
    return out;
}

void TraceTile(const SurfaceLayer &layer, const Camera &camera, ROI tile,
               std::vector<SurfaceHits> *hits) {
    const int w = tile.Width(), h = tile.Height();
    if (hits->size() < size_t(w) * size_t(h)) hits->resize(size_t(w) * size_t(h));
    if (layer.Active() && layer.raster && layer.raster->Matches(camera)) {
        layer.scene->FinishTile(*layer.raster, camera, tile, layer.occludeOnly, hits);
        return;
    }
    Ray rays[16];
    for (int y = tile.y0; y < tile.y1; ++y)
        for (int x0 = tile.x0; x0 < tile.x1; x0 += 16) {
            int n = std::min(16, tile.x1 - x0);
            for (int i = 0; i < n; ++i) rays[i] = camera.GenerateRay(x0 + i + 0.5, y + 0.5);
            SurfaceHits *out = &(*hits)[size_t(y - tile.y0) * w + (x0 - tile.x0)];
            if (!layer.Active()) {
                for (int i = 0; i < n; ++i) out[i].Clear();
                continue;
            }
            layer.scene->Trace16(rays, n, camera, layer.occludeOnly, out);
        }
}

}  // namespace fluoray
