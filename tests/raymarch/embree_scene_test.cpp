// EmbreeScene (raymarch/embree_scene.h): every crossing found once, in order, at the
// analytic distance; packets agree with single rays; the transform and the headlight.
#include <cmath>

#include <gtest/gtest.h>

#include "core/error.h"
#include "raymarch/embree_scene.h"
#include "render/mesh_test_util.h"

using namespace fluoray;

TEST(EmbreeScene, RayThroughPolesHitsEachSurfaceOnce) {
    // The axis ray meets the sphere exactly at its two pole vertices, each shared by 48
    // triangles: robust intersection reports them, twin merging keeps one hit each.
    EmbreeScene scene({test::MakeSphere({0, 0, 0}, 2.0f)});
    Camera cam;
    cam.position = glm::dvec3(0, 0, -10);
    Ray ray;
    ray.o = {0, 0, -10};
    ray.d = {0, 0, 1};
    SurfaceHits hits;
    scene.Trace(ray, cam, false, &hits);
    ASSERT_EQ(hits.hits.size(), 2u);
    EXPECT_FLOAT_EQ(hits.hits[0].t, 8.0f);
    EXPECT_FLOAT_EQ(hits.hits[1].t, 12.0f);
    EXPECT_FLOAT_EQ(hits.hits[0].depth, 8.0f);
    // Both normals face the eye (two-sided), so both are lit head on.
    EXPECT_NEAR(hits.hits[0].normal.z, -1.0f, 1e-6f);
    EXPECT_NEAR(hits.hits[1].normal.z, -1.0f, 1e-6f);
    // Headlight at λ = 1 with the defaults: rgb = max(Kd + 0.2, 0.3·Kd) = 1.2, α = 0.7.
    EXPECT_NEAR(hits.hits[0].rgba.r, 1.2f * 0.7f, 1e-5f);
    EXPECT_NEAR(hits.hits[0].rgba.a, 0.7f, 1e-7f);
}

TEST(EmbreeScene, OffAxisRaysMatchTheSphereAndPacketsMatchSingleRays) {
    EmbreeScene scene({test::MakeSphere({8, 8, 8}, 5.0f, 64, 128)});
    Camera cam;
    cam.width = cam.height = 16;
    cam.position = glm::dvec3(8, 8, -2);
    cam.halfHeight = 8.0;
    std::vector<SurfaceHits> tile;
    TraceTile({&scene, false}, cam, ROI{0, 16, 0, 16}, &tile);
    int crossed = 0;
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x) {
            Ray ray = cam.GenerateRay(x + 0.5, y + 0.5);
            SurfaceHits single;
            scene.Trace(ray, cam, false, &single);
            const SurfaceHits &packet = tile[y * 16 + x];
            ASSERT_EQ(single.hits.size(), packet.hits.size()) << x << "," << y;
            for (size_t i = 0; i < single.hits.size(); ++i) {
                EXPECT_EQ(single.hits[i].t, packet.hits[i].t);
                EXPECT_EQ(single.hits[i].rgba, packet.hits[i].rgba);
            }
            double r2 = std::pow(ray.o.x - 8.0, 2) + std::pow(ray.o.y - 8.0, 2);
            if (r2 < 4.5 * 4.5) {  // well inside the outline: two crossings
                ASSERT_EQ(single.hits.size(), 2u);
                double half = std::sqrt(25.0 - r2);
                // The tessellated sphere lies within 5·(1 − cos(π/64)) of the true one.
                EXPECT_NEAR(single.hits[0].t, 10.0 - half, 0.01);
                EXPECT_NEAR(single.hits[1].t, 10.0 + half, 0.01);
                ++crossed;
            } else if (r2 > 5.1 * 5.1) {
                EXPECT_TRUE(single.Empty());
            }
        }
    EXPECT_GT(crossed, 40);
}

TEST(EmbreeScene, TransformScalesRotatesAndTranslates) {
    // The quad [−1, 1]² at z = 0, scaled ×3, turned 90° about x ((x, y, z) → (x, −z, y):
    // its plane becomes y = 0 with z in [−3, 3]), then moved to y = 5. A ray along +y
    // from y = 0 meets it at t = 5.
    Mesh quad = test::MakeQuad(-1, 1, -1, 1, 0.0f);
    quad.transform.scale = {3, 3, 3};
    quad.transform.rotateDeg = {90, 0, 0};
    quad.transform.translate = {0, 5, 0};
    EmbreeScene scene({quad});
    Camera cam;
    Ray ray;
    ray.o = {0.5f, 0, 2.5f};
    ray.d = {0, 1, 0};
    SurfaceHits hits;
    scene.Trace(ray, cam, false, &hits);
    ASSERT_EQ(hits.hits.size(), 1u);
    EXPECT_NEAR(hits.hits[0].t, 5.0f, 1e-5f);
    // z = 2.5 lies inside the scaled, turned quad (|z| ≤ 3); z = 3.5 does not.
    ray.o.z = 3.5f;
    scene.Trace(ray, cam, false, &hits);
    EXPECT_TRUE(hits.Empty());
    // A zero scale and a triangle past the vertices are errors.
    Mesh flat = test::MakeQuad(0, 1, 0, 1, 0);
    flat.transform.scale = {1, 0, 1};
    EXPECT_THROW(EmbreeScene({flat}), Error);
    Mesh bad = test::MakeQuad(0, 1, 0, 1, 0);
    bad.triangles.push_back({0, 1, 7});
    EXPECT_THROW(EmbreeScene({bad}), Error);
}

TEST(EmbreeScene, InvisibleAndEmptyMeshesTraceNothing) {
    Mesh m = test::MakeSphere({0, 0, 0}, 1.0f);
    m.visible = false;
    EmbreeScene scene({m});
    EXPECT_TRUE(scene.Empty());
    EXPECT_FALSE((SurfaceLayer{&scene, false}.Active()));
    SurfaceHits hits;
    hits.hits.resize(3);
    Ray ray;
    ray.o = {0, 0, -5};
    scene.Trace(ray, Camera{}, false, &hits);
    EXPECT_TRUE(hits.Empty());
}
