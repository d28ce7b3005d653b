// PrimaryRaster (raymarch/primary_raster.h) through TraceTile: the rasterized hits of an
// orthographic frame are the traced ones (Embree, embree_scene.h) — same surfaces, same
// order, the same depths to float rounding — and a pixel centre on a shared edge or
// vertex meets its surface exactly once.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "raymarch/embree_scene.h"
#include "render/mesh_test_util.h"

using namespace fluoray;

namespace {

// Looks along +z from z = −5 at the n×n square [0, n]² × z: pixel (i, j) has its
// centre at (i + ½, j + ½).
Camera SquareCamera(int n, glm::dvec3 forward = {0, 0, 1}) {
    Camera cam;
    cam.width = cam.height = n;
    cam.halfHeight = 0.5 * n;
    cam.forward = forward;
    cam.position = glm::dvec3(0.5 * n, 0.5 * n, 0.5 * n) - forward * (0.5 * n + 5.0);
    if (forward.z < 0) cam.right = {-1, 0, 0};  // seen from behind: mirrored columns
    return cam;
}

// A flat grid of cells × cells squares, each cut along a diagonal, corner (x0, y0),
// spacing h, at depth z.
Mesh MakeGrid(int cells, double x0, double y0, double h, float z) {
    Mesh m;
    m.name = "grid";
    for (int j = 0; j <= cells; ++j)
        for (int i = 0; i <= cells; ++i)
            m.positions.push_back(glm::vec3(float(x0 + i * h), float(y0 + j * h), z));
    auto at = [&](int i, int j) { return uint32_t(j * (cells + 1) + i); };
    for (int j = 0; j < cells; ++j)
        for (int i = 0; i < cells; ++i) {
            m.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
            m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
        }
    return m;
}

// Every pixel's hits of a frame: rasterized (with the frame's raster) or traced.
std::vector<SurfaceHits> FrameHits(const EmbreeScene &scene, const Camera &cam, bool raster) {
    std::unique_ptr<PrimaryRaster> r = raster ? scene.Rasterize(cam) : nullptr;
    if (raster) {
        EXPECT_NE(r, nullptr);
    }
    std::vector<SurfaceHits> frame(size_t(cam.width) * cam.height), tile;
    for (int y0 = 0; y0 < cam.height; y0 += 16)
        for (int x0 = 0; x0 < cam.width; x0 += 16) {
            ROI roi{x0, std::min(x0 + 16, cam.width), y0, std::min(y0 + 16, cam.height)};
            TraceTile({&scene, false, r.get()}, cam, roi, &tile);
            for (int y = roi.y0; y < roi.y1; ++y)
                for (int x = roi.x0; x < roi.x1; ++x)
                    frame[size_t(y) * cam.width + x] =
                        tile[size_t(y - y0) * roi.Width() + (x - x0)];
        }
    return frame;
}

// Rasterized and traced hits agree: counts, surfaces, order; t and shading to rounding.
// Returns the number of hits.
size_t ExpectRasterMatchesTrace(const EmbreeScene &scene, const Camera &cam) {
    std::vector<SurfaceHits> raster = FrameHits(scene, cam, true);
    std::vector<SurfaceHits> traced = FrameHits(scene, cam, false);
    size_t total = 0;
    for (size_t p = 0; p < raster.size(); ++p) {
        const std::vector<SurfaceHit> &a = raster[p].hits, &b = traced[p].hits;
        EXPECT_EQ(a.size(), b.size()) << "pixel " << p % cam.width << "," << p / cam.width;
        if (a.size() != b.size()) return 0;
        for (size_t i = 0; i < a.size(); ++i) {
            EXPECT_NEAR(a[i].t, b[i].t, 1e-4f * std::max(1.0f, b[i].t));
            EXPECT_NEAR(a[i].depth, b[i].depth, 1e-4f * std::max(1.0f, b[i].t));
            EXPECT_EQ(a[i].geometry, b[i].geometry);
            for (int c = 0; c < 4; ++c) EXPECT_NEAR(a[i].rgba[c], b[i].rgba[c], 1e-4f);
            for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[i].normal[c], b[i].normal[c], 1e-4f);
            if (i > 0) {
                EXPECT_LE(a[i - 1].t, a[i].t);
            }
        }
        total += a.size();
    }
    return total;
}

}  // namespace

TEST(PrimaryRaster, NestedSpheresGiveEveryLayerInOrderFromBothSides) {
    // Ten nested transparent spheres: a ray through the middle meets twenty surfaces.
    std::vector<Mesh> meshes;
    for (int k = 1; k <= 10; ++k)
        meshes.push_back(test::MakeSphere({16, 16, 16}, 1.5f * k, 32, 64));
    EmbreeScene scene(meshes);
    for (glm::dvec3 forward : {glm::dvec3(0, 0, 1), glm::dvec3(0, 0, -1)}) {
        Camera cam = SquareCamera(32, forward);
        EXPECT_GT(ExpectRasterMatchesTrace(scene, cam), 4000u);
        // The centre pixel's ray passes ½ pixel off the axis: 2·10 crossings, at the
        // analytic distances of the tessellated spheres (within 1.5k·(1 − cos(π/32))).
        std::vector<SurfaceHits> hits = FrameHits(scene, cam, true);
        const std::vector<SurfaceHit> &h = hits[16 * 32 + 16].hits;
        ASSERT_EQ(h.size(), 20u);
        const double r2 = 0.5 * 0.5 + 0.5 * 0.5, eyeToCentre = 16.0 + 5.0;
        for (int k = 1; k <= 10; ++k) {
            const double half = std::sqrt(std::pow(1.5 * k, 2) - r2);
            const double tol = 1.5 * k * (1.0 - std::cos(3.14159265 / 32)) + 1e-4;
            EXPECT_NEAR(h[10 - k].t, eyeToCentre - half, tol) << k;
            EXPECT_NEAR(h[9 + k].t, eyeToCentre + half, tol) << k;
            EXPECT_EQ(h[10 - k].geometry, uint32_t(k - 1));
        }
    }
}

TEST(PrimaryRaster, RandomTriangleSoupMatchesTracing) {
    // 400 random triangles, sizes from a tenth of a pixel to half the picture, in a
    // slab seen from the front, from behind and obliquely: many overlapping layers.
    std::mt19937 rng(12345);
    std::uniform_real_distribution<float> pos(-4.0f, 36.0f), size(0.1f, 16.0f);
    Mesh soup;
    soup.name = "soup";
    for (int i = 0; i < 400; ++i) {
        // Depths within [0, 32]: every crossing lies well inside t ≥ 0.
        glm::vec3 c(pos(rng), pos(rng), 16.0f + 0.2f * (pos(rng) - 16.0f));
        float s = size(rng);
        std::uniform_real_distribution<float> off(-s, s),
            offZ(-std::min(s, 8.0f), std::min(s, 8.0f));
        for (int k = 0; k < 3; ++k)
            soup.positions.push_back(c + glm::vec3(off(rng), off(rng), offZ(rng)));
        soup.triangles.push_back({uint32_t(3 * i), uint32_t(3 * i + 1), uint32_t(3 * i + 2)});
    }
    EmbreeScene scene({soup});
    EXPECT_GT(ExpectRasterMatchesTrace(scene, SquareCamera(32)), 3000u);
    EXPECT_GT(ExpectRasterMatchesTrace(scene, SquareCamera(32, {0, 0, -1})), 3000u);
    Camera oblique = SquareCamera(32, glm::normalize(glm::dvec3(0.3, -0.2, 1.0)));
    oblique.right = glm::normalize(glm::cross(oblique.forward, glm::dvec3(0, -1, 0)));
    oblique.down = glm::cross(oblique.forward, oblique.right);
    EXPECT_GT(ExpectRasterMatchesTrace(scene, oblique), 3000u);
}

TEST(PrimaryRaster, CentresOnSharedEdgesAndVerticesMeetTheSurfaceOnce) {
    // Grid A has a vertex at every pixel centre (each shared by up to six triangles);
    // grid B's cell diagonals run through every pixel centre. Every centre inside a
    // grid meets it exactly once, rasterized or traced (robust, twins merged). (On the
    // grid's outline the fill rule takes only the top and left edges.)
    const Camera cam = SquareCamera(32);
    for (const Mesh &grid :
         {MakeGrid(24, 4.5, 4.5, 1.0, 3.0f), MakeGrid(24, 4.0, 4.0, 1.0, 3.0f)}) {
        EmbreeScene scene({grid});
        // The raster's own crossings, before any twin merge: one triangle per centre.
        std::unique_ptr<PrimaryRaster> r = scene.Rasterize(cam);
        TileCrossings raw;
        r->Crossings(ROI{0, 32, 0, 32}, &raw);
        for (int y = 5; y < 28; ++y)
            for (int x = 5; x < 28; ++x)
                ASSERT_EQ(raw.Count(size_t(y) * 32 + x), 1u) << x << "," << y;
        for (bool raster : {true, false}) {
            std::vector<SurfaceHits> hits = FrameHits(scene, cam, raster);
            for (int y = 5; y < 28; ++y)
                for (int x = 5; x < 28; ++x) {
                    const std::vector<SurfaceHit> &h = hits[size_t(y) * 32 + x].hits;
                    ASSERT_EQ(h.size(), 1u) << x << "," << y << (raster ? " raster" : "");
                    EXPECT_FLOAT_EQ(h[0].t, 8.0f);
                }
        }
    }
}

TEST(PrimaryRaster, CoplanarDuplicatesAreTwoMeshesOrOneTwin) {
    // The same quad in two meshes: two surfaces at the same depth. A quad whose mesh
    // holds every triangle twice: one surface (twins of one mesh, same side, merge).
    const Camera cam = SquareCamera(32);
    Mesh quad = test::MakeQuad(4, 28, 4, 28, 6.0f);
    Mesh doubled = quad;
    doubled.triangles.insert(doubled.triangles.end(), quad.triangles.begin(), quad.triangles.end());
    EmbreeScene two({quad, quad}), one({doubled});
    std::vector<SurfaceHits> a = FrameHits(two, cam, true), b = FrameHits(one, cam, true);
    for (int y = 5; y < 27; ++y)
        for (int x = 5; x < 27; ++x) {
            const size_t p = size_t(y) * 32 + x;
            ASSERT_EQ(a[p].hits.size(), 2u);
            EXPECT_EQ(a[p].hits[0].t, a[p].hits[1].t);
            EXPECT_NE(a[p].hits[0].geometry, a[p].hits[1].geometry);
            ASSERT_EQ(b[p].hits.size(), 1u);
        }
    ExpectRasterMatchesTrace(two, cam);
    ExpectRasterMatchesTrace(one, cam);
}

TEST(PrimaryRaster, HitsAreShadedByTheHeadlightWithEachMeshsOwnShininess) {
    // Three quads one behind the other, their normals tilted by known angles from the
    // view direction, with alternating shininess (5, 40, 5): a tile's hits are shaded in
    // one batch of specular powers, and each hit must still get its own mesh's exponent
    // and colour. Expected: rgb = max(λ·Kd + Ks·λ^shininess, ambient·Kd)·alpha with
    // λ = cos(tilt) (core/mesh.h), by std::pow.
    const Camera cam = SquareCamera(32);
    struct Layer {
        float z, tiltRad, shininess, specular, ambient, alpha;
        glm::vec3 kd;
    };
    const Layer layers[] = {{2.0f, 0.3f, 5.0f, 0.2f, 0.3f, 0.6f, {1.0f, 0.5f, 0.25f}},
                            {4.0f, 0.7f, 40.0f, 0.5f, 0.1f, 0.4f, {0.2f, 0.9f, 0.6f}},
                            {6.0f, 1.1f, 5.0f, 0.3f, 0.5f, 0.8f, {0.7f, 0.7f, 0.1f}}};
    std::vector<Mesh> meshes;
    for (const Layer &l : layers) {
        Mesh quad = test::MakeQuad(2, 30, 2, 30, l.z);
        quad.normals.assign(4, glm::vec3(std::sin(l.tiltRad), 0.0f, -std::cos(l.tiltRad)));
        quad.look.color = l.kd, quad.look.alpha = l.alpha, quad.look.ambient = l.ambient;
        quad.look.specular = l.specular, quad.look.shininess = l.shininess;
        meshes.push_back(quad);
    }
    EmbreeScene scene(meshes);
    for (bool raster : {true, false}) {
        std::vector<SurfaceHits> hits = FrameHits(scene, cam, raster);
        for (int y = 3; y < 29; ++y)
            for (int x = 3; x < 29; ++x) {
                const std::vector<SurfaceHit> &h = hits[size_t(y) * 32 + x].hits;
                ASSERT_EQ(h.size(), 3u) << x << "," << y;
                for (int k = 0; k < 3; ++k) {
                    const Layer &l = layers[k];
                    const double lambda = std::cos(double(l.tiltRad));
                    const double spec = l.specular * std::pow(lambda, double(l.shininess));
                    for (int c = 0; c < 3; ++c) {
                        const double rgb =
                            std::max(lambda * l.kd[c] + spec, double(l.ambient) * l.kd[c]);
                        EXPECT_NEAR(h[k].rgba[c], rgb * l.alpha, 2e-6)
                            << x << "," << y << " layer " << k << (raster ? " raster" : "");
                    }
                    EXPECT_EQ(h[k].rgba.a, l.alpha);
                }
            }
    }
}

TEST(PrimaryRaster, HitsAreShadedByTheNormalsInterpolatedAtTheirCrossing) {
    // A wavy height field with random vertex normals, and a patch of zero normals (they
    // cancel: the geometric normal stands in). One layer: every pixel centre inside has
    // one crossing, and its hit's normal is n = (1 − u − v)·n0 + u·n1 + v·n2 at that
    // crossing's barycentrics (or cross(p1 − p0, p2 − p0)), unit, turned to the eye.
    const Camera cam = SquareCamera(32);
    const int cells = 23;
    Mesh field = MakeGrid(cells, 4.3, 4.6, 1.0, 0.0f);  // no centre on an edge
    std::mt19937 rng(99);
    std::uniform_real_distribution<float> coord(-1.0f, 1.0f);
    for (size_t i = 0; i < field.positions.size(); ++i) {
        glm::vec3 &p = field.positions[i];
        p.z = 8.0f + 1.5f * std::sin(0.4f * p.x) * std::cos(0.3f * p.y);
        const int gx = int(i) % (cells + 1), gy = int(i) / (cells + 1);
        const bool zero = gx >= 6 && gx <= 11 && gy >= 6 && gy <= 11;
        field.normals.push_back(
            zero ? glm::vec3(0.0f)
                 : glm::normalize(glm::vec3(coord(rng), coord(rng), coord(rng) - 1.5f)));
    }
    EmbreeScene scene({field});
    std::vector<SurfaceHits> hits = FrameHits(scene, cam, true);
    std::unique_ptr<PrimaryRaster> r = scene.Rasterize(cam);
    ASSERT_NE(r, nullptr);
    int geometricPixels = 0;
    TileCrossings raw;
    for (int y0 = 0; y0 < 32; y0 += 16)
        for (int x0 = 0; x0 < 32; x0 += 16) {
            r->Crossings(ROI{x0, x0 + 16, y0, y0 + 16}, &raw);
            for (int y = std::max(y0, 5); y < std::min(y0 + 16, 27); ++y)
                for (int x = std::max(x0, 5); x < std::min(x0 + 16, 27); ++x) {
                    const size_t i = size_t(y - y0) * 16 + (x - x0);
                    ASSERT_EQ(raw.Count(i), 1u) << x << "," << y;
                    const MeshCrossing &c = raw.At(i)[0];
                    const glm::uvec3 tri = field.triangles[c.primitive];
                    const glm::vec3 *nv = field.normals.data(), *pv = field.positions.data();
                    glm::vec3 n =
                        (1.0f - c.u - c.v) * nv[tri.x] + c.u * nv[tri.y] + c.v * nv[tri.z];
                    if (glm::dot(n, n) <= 1e-12f) {
                        n = glm::cross(pv[tri.y] - pv[tri.x], pv[tri.z] - pv[tri.x]);
                        ++geometricPixels;
                    }
                    n = glm::normalize(n);
                    if (n.z > 0.0f) n = -n;  // the view is along +z
                    const std::vector<SurfaceHit> &h = hits[size_t(y) * 32 + x].hits;
                    ASSERT_EQ(h.size(), 1u);
                    for (int k = 0; k < 3; ++k)
                        EXPECT_NEAR(h[0].normal[k], n[k], 1e-6f) << x << "," << y;
                }
        }
    EXPECT_GT(geometricPixels, 9);  // the zero patch covers 5 × 5 cells
    ExpectRasterMatchesTrace(scene, cam);
}

TEST(PrimaryRaster, DepthsAreThoseOfTheCamerasPixelRays) {
    // FinishTile makes the tile's pixel rays itself (columns and rows hoisted): every
    // hit's depth must be Depth(GenerateRay(x + ½, y + ½).o) + t·(d·forward) to the bit,
    // here for an oblique view of a non-square image with partial tiles and a window
    // whose half sizes are not round numbers. (An orthographic origin's depth is zero
    // but for the rounding of the origin to float: the scene lies 4096 from the world
    // origin, so that rounding shows in the depths.)
    const glm::vec3 far(4096.0f, -4096.0f, 4096.0f);
    Mesh soup;
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> pos(-2.0f, 34.0f);
    for (int i = 0; i < 300; ++i) {
        glm::vec3 c(pos(rng), pos(rng), 16.0f + 0.3f * (pos(rng) - 16.0f));
        for (int k = 0; k < 3; ++k)
            soup.positions.push_back(far + c + glm::vec3(pos(rng), pos(rng), pos(rng)) * 0.2f);
        soup.triangles.push_back({uint32_t(3 * i), uint32_t(3 * i + 1), uint32_t(3 * i + 2)});
    }
    EmbreeScene scene({soup});
    Camera cam = SquareCamera(32, glm::normalize(glm::dvec3(0.2, 0.35, 1.0)));
    cam.right = glm::normalize(glm::cross(cam.forward, glm::dvec3(0, -1, 0)));
    cam.down = glm::cross(cam.forward, cam.right);
    cam.width = 41, cam.height = 27, cam.halfHeight = 13.37;
    cam.position += glm::dvec3(far);
    std::vector<SurfaceHits> hits = FrameHits(scene, cam, true);
    const float depthPerT = float(glm::dot(glm::dvec3(glm::vec3(cam.forward)), cam.forward));
    size_t checked = 0;
    for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x)
            for (const SurfaceHit &h : hits[size_t(y) * cam.width + x].hits) {
                const float depth0 = cam.Depth(cam.GenerateRay(x + 0.5, y + 0.5).o);
                ASSERT_EQ(h.depth, depth0 + h.t * depthPerT) << x << "," << y;
                ++checked;
            }
    EXPECT_GT(checked, 500u);
}

TEST(PrimaryRaster, FixedPointRoundingIsLlround) {
    // Halves round away from zero; the neighbours of halves and of integers, and values
    // past 2^52 (already integers) and up to the raster's 2^56, as std::llround does.
    std::vector<double> xs = {0.0,
                              -0.0,
                              0.5,
                              -0.5,
                              1.5,
                              -1.5,
                              2.5,
                              -2.5,
                              0.49999999999999994,
                              -0.49999999999999994,
                              4503599627370495.5,
                              -4503599627370495.5,
                              4503599627370497.0,
                              72057594037927936.0,
                              -72057594037927935.0};
    for (double h = 0.5; h < 1e6; h = h * 3.0 + 0.5)
        for (double x : {h, std::nextafter(h, 0.0), std::nextafter(h, 1e300), h + 0.5})
            xs.insert(xs.end(), {x, -x});
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> wide(-1e12, 1e12);
    for (int i = 0; i < 1000; ++i) xs.push_back(wide(rng));
    for (double x : xs) EXPECT_EQ(RoundHalfAway(x), std::llround(x)) << x;
}

TEST(PrimaryRaster, VerticesFarOutsideThePictureAndOtherCameras) {
    // A quad 10^6 pixels across (edge functions past int64's range for this raster's
    // fixed point) still covers every pixel once, at its depth.
    const Camera cam = SquareCamera(32);
    EmbreeScene big({test::MakeQuad(-1e6f, 1e6f, -1e6f, 1e6f, 2.0f)});
    std::vector<SurfaceHits> hits = FrameHits(big, cam, true);
    for (const SurfaceHits &h : hits) {
        ASSERT_EQ(h.hits.size(), 1u);
        EXPECT_FLOAT_EQ(h.hits[0].t, 7.0f);
    }
    // Small triangles (a grid of 1-pixel cells, their coverage found by the build) in the
    // same view as those vertices far out: the same hits as traced, every pixel of the
    // grid crossed by it once and by the quad once.
    EmbreeScene mixed(
        {test::MakeQuad(-1e6f, 1e6f, -1e6f, 1e6f, 2.0f), MakeGrid(24, 4.25, 4.25, 1.0, 3.0f)});
    EXPECT_EQ(ExpectRasterMatchesTrace(mixed, cam), 32u * 32u + 24u * 24u);
    // A raster made for another camera is not used: TraceTile traces instead.
    EmbreeScene sphere({test::MakeSphere({16, 16, 16}, 8.0f)});
    std::unique_ptr<PrimaryRaster> other = sphere.Rasterize(SquareCamera(32, {0, 0, -1}));
    ASSERT_NE(other, nullptr);
    EXPECT_FALSE(other->Matches(cam));
    std::vector<SurfaceHits> withOther, traced;
    TraceTile({&sphere, false, other.get()}, cam, ROI{8, 24, 8, 24}, &withOther);
    TraceTile({&sphere, false}, cam, ROI{8, 24, 8, 24}, &traced);
    for (size_t p = 0; p < 256; ++p) {
        ASSERT_EQ(withOther[p].hits.size(), traced[p].hits.size());
        for (size_t i = 0; i < traced[p].hits.size(); ++i)
            EXPECT_EQ(withOther[p].hits[i].t, traced[p].hits[i].t);
    }
    // Images past 16-bit bin coordinates are traced: no raster.
    Camera wide = cam;
    wide.width = 1 << 20, wide.height = 1;
    EXPECT_EQ(sphere.Rasterize(wide), nullptr);
    wide.width = 16 * 32767;  // 32767 bins of 16 pixels: still rasterized
    EXPECT_NE(sphere.Rasterize(wide), nullptr);
    // Perspective views are traced: no raster.
    Camera persp = cam;
    persp.projection = Projection::Perspective;
    EXPECT_EQ(sphere.Rasterize(persp), nullptr);
}
