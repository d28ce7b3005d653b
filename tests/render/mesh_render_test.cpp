// Meshes composited into the ray integral (spec section 9): closed forms on the sample
// grid, depth order from both sides, MIP occlusion, analytic depths, depth groups and
// scene files with meshes. Meshes are generated here, written as OBJ and read back.
#include <cmath>
#include <cstring>
#include <map>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/phantom.h"
#include "io/mesh_file.h"
#include "io/obj.h"
#include "io/ply.h"
#include "io/scene_file.h"
#include "io/stl.h"
#include "io/test_util.h"
#include "raymarch/depth_group.h"
#include "raymarch/embree_scene.h"
#include "raymarch/render.h"
#include "raymarch/surface_render.h"
#include "render/mesh_test_util.h"
#include "render/scene_renderer.h"

using namespace fluoray;

namespace {

using dvec4 = glm::dvec4;

// n identical premultiplied samples c composited front to back, in closed form:
// alpha 1 − (1 − a)^n, colour c·(1 − (1 − a)^n)/a (a geometric series).
dvec4 Samples(dvec4 c, int n) {
    double keep = std::pow(1.0 - c.a, n);
    return dvec4(glm::dvec3(c) * (1.0 - keep) / c.a, 1.0 - keep);
}
dvec4 Over(dvec4 front, dvec4 back) {
    return front + (1.0 - front.a) * back;
}

// The mesh headlight at normal incidence (λ = 1): rgb = max(Kd + Ks, Ka), premultiplied.
dvec4 HeadOn(glm::dvec3 kd, double alpha, double ks = 0.2, double ka = 0.3) {
    glm::dvec3 rgb = glm::max(kd + ks, ka * kd);
    return dvec4(rgb * alpha, alpha);
}

void ExpectNear(glm::vec4 got, dvec4 want, double tol = 1e-5) {
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(got[i], want[i], tol) << "component " << i;
}

Volume Filled(glm::ivec3 n, float value) {
    Volume v(n, VoxelType::U8);
    for (int z = 0; z < n.z; ++z)
        for (int y = 0; y < n.y; ++y)
            for (int x = 0; x < n.x; ++x) v.SetValue(x, y, z, value);
    v.ComputeRange();
    return v;
}

// γ = 1, offset 1, A = 0.1, white, r = 1: a sample of raw x has t = x, α_s = t (k = 1),
// colour (A t², A t), spec section 1 steps 5-7.
TransferFunction LinearTf() {
    TransferFunction tf;
    tf.gamma3d = 1.0f;
    tf.alpha = 0.1f;
    tf.sampleRate = 1.0f;
    return tf;
}
dvec4 LinearSample(double x) {
    double a = 0.1;
    return dvec4(a * x * x, a * x * x, a * x * x, a * x);
}

// Orthographic camera along the z axis through (cx, cy): from the front (eye at z < 0,
// looking along +z) or from the back (looking along −z). Odd sizes put the centre
// pixel's ray exactly through (cx, cy).
Camera AxisCamera(float cx, float cy, float zEye, bool fromBack, int size, double halfHeight) {
    Camera c;
    c.projection = Projection::Orthographic;
    c.width = c.height = size;
    c.position = glm::dvec3(cx, cy, zEye);
    c.forward = fromBack ? glm::dvec3(0, 0, -1) : glm::dvec3(0, 0, 1);
    c.right = fromBack ? glm::dvec3(-1, 0, 0) : glm::dvec3(1, 0, 0);
    c.down = glm::dvec3(0, 1, 0);
    c.halfHeight = halfHeight;
    return c;
}

// Writes a mesh as OBJ and reads it back: what the renderer sees went through io/obj.
Mesh ThroughObj(const Mesh &m, const test::TempDir &dir, const std::string &name) {
    WriteObj(dir.Path(name), m);
    Mesh back = ReadMesh(dir.Path(name));
    back.look = m.look;
    back.transform = m.transform;
    return back;
}

glm::vec4 CentrePixel(const ChannelImage &img) {
    return img.image.Pixel(img.image.width / 2, img.image.height / 2);
}

}  // namespace

TEST(MeshRender, SphereInSlabEqualsClosedFormOnTheSampleGrid) {
    test::TempDir dir;
    // Slab 16×16×32 of raw 128; samples at z = j + ½ (r = 1, spacing 1).
    const Volume vol = Filled({16, 16, 32}, 128.0f);
    Mesh sphere = test::MakeSphere({8.0f, 8.0f, 16.3f}, 8.0f);
    sphere.look.color = {0.2f, 0.4f, 0.6f};
    sphere.look.alpha = 0.5f;
    EmbreeScene meshes({ThroughObj(sphere, dir, "sphere.obj")});
    Camera cam = AxisCamera(8.0f, 8.0f, -10.0f, false, 9, 8.0);
    MarchSettings ms;
    ChannelImage img = RenderChannelWithSurfaces(vol, LinearTf(), ms, cam, {&meshes, false});

    // The centre ray meets the poles at z = 8.3 and z = 24.3: 8 samples (z = 0.5…7.5),
    // the front surface, 16 samples (8.5…23.5), the back surface, 8 samples (24.5…31.5).
    const dvec4 s = LinearSample(128.0 / 255.0);
    const dvec4 h = HeadOn({0.2, 0.4, 0.6}, 0.5);
    dvec4 want = Over(Samples(s, 8), Over(h, Over(Samples(s, 16), Over(h, Samples(s, 8)))));
    ExpectNear(CentrePixel(img), want);
    // Without the sphere the same pixel is 32 samples.
    ChannelImage plain = RenderChannel(vol, LinearTf(), ms, cam);
    ExpectNear(CentrePixel(plain), Samples(s, 32));
}

TEST(MeshRender, HitsBetweenTwoSamplesCompositeInOrderBeforeTheNext) {
    // Two shells 0.1 voxel apart, red outside and blue inside: the centre ray crosses both
    // between the samples at z = 7.5 and 8.5 (and again between 23.5 and 24.5), so the
    // marchers must composite both hits, in order, before the sample after them.
    test::TempDir dir;
    const Volume vol = Filled({16, 16, 32}, 128.0f);
    Mesh outer = test::MakeSphere({8.0f, 8.0f, 16.3f}, 8.0f),
         inner = test::MakeSphere({8.0f, 8.0f, 16.3f}, 7.9f);
    outer.look.color = {1.0f, 0.0f, 0.0f}, inner.look.color = {0.0f, 0.0f, 1.0f};
    outer.look.alpha = inner.look.alpha = 0.5f;
    EmbreeScene meshes({ThroughObj(outer, dir, "outer.obj"), ThroughObj(inner, dir, "inner.obj")});
    const dvec4 s = LinearSample(128.0 / 255.0);
    const dvec4 ho = HeadOn({1, 0, 0}, 0.5), hi = HeadOn({0, 0, 1}, 0.5);
    // Front: poles at z = 8.3 and 8.4, back: 24.2 and 24.3. From the back, samples at
    // z = 31.5 … 24.5, the poles at 24.3 and 24.2, 16 samples, 8.4 and 8.3, 8 samples.
    const dvec4 want = Over(
        Samples(s, 8), Over(ho, Over(hi, Over(Samples(s, 16), Over(hi, Over(ho, Samples(s, 8)))))));
    for (bool fromBack : {false, true})
        for (bool reference : {false, true}) {
            Camera cam = AxisCamera(8.0f, 8.0f, fromBack ? 42.0f : -10.0f, fromBack, 9, 8.0);
            MarchSettings ms;
            ms.reference = reference;
            ChannelImage img =
                RenderChannelWithSurfaces(vol, LinearTf(), ms, cam, {&meshes, false});
            SCOPED_TRACE(std::string(fromBack ? "back" : "front") + (reference ? " ref" : " fast"));
            ExpectNear(CentrePixel(img), want);
        }
}

TEST(MeshRender, NestedTransparentSpheresCompositeInDepthOrderFromBothSides) {
    test::TempDir dir;
    // Volume 32³: raw 128 for z < 16, empty behind, so the two views differ.
    Volume vol({32, 32, 32}, VoxelType::U8);
    for (int z = 0; z < 16; ++z)
        for (int y = 0; y < 32; ++y)
            for (int x = 0; x < 32; ++x) vol.SetValue(x, y, z, 128.0f);
    vol.ComputeRange();
    Mesh outer = test::MakeSphere({16, 16, 16}, 10.0f),
         inner = test::MakeSphere({16, 16, 16}, 5.0f);
    outer.look.color = {1.0f, 0.0f, 0.0f}, outer.look.alpha = 0.5f;
    inner.look.color = {0.0f, 0.0f, 1.0f}, inner.look.alpha = 0.4f;
    EmbreeScene meshes({ThroughObj(outer, dir, "outer.obj"), ThroughObj(inner, dir, "inner.obj")});
    const dvec4 s = LinearSample(128.0 / 255.0);
    const dvec4 o = HeadOn({1, 0, 0}, 0.5), i = HeadOn({0, 0, 1}, 0.4);
    MarchSettings ms;

    // Front (+z): surfaces at z = 6, 11, 21, 26; full samples z = 0.5…15.5.
    //   6 samples, outer, 5 samples, inner, 5 samples, (empty) inner, outer.
    ChannelImage front = RenderChannelWithSurfaces(
        vol, LinearTf(), ms, AxisCamera(16, 16, -10, false, 9, 16), {&meshes, false});
    dvec4 wantFront =
        Over(Samples(s, 6), Over(o, Over(Samples(s, 5), Over(i, Over(Samples(s, 5), Over(i, o))))));
    ExpectNear(CentrePixel(front), wantFront);

    // Back (−z): outer, inner, 5 full samples, inner, 5 samples, outer, 6 samples.
    ChannelImage back = RenderChannelWithSurfaces(
        vol, LinearTf(), ms, AxisCamera(16, 16, 42, true, 9, 16), {&meshes, false});
    dvec4 wantBack =
        Over(o, Over(i, Over(Samples(s, 5), Over(i, Over(Samples(s, 5), Over(o, Samples(s, 6)))))));
    ExpectNear(CentrePixel(back), wantBack);
    // The order matters: mesh by mesh (outer twice, then inner twice) is another colour.
    dvec4 meshOrder =
        Over(o, Over(o, Over(i, Over(i, Over(Samples(s, 5), Over(Samples(s, 5), Samples(s, 6)))))));
    EXPECT_GT(glm::length(glm::dvec4(CentrePixel(back)) - meshOrder), 1e-3);
}

TEST(MeshRender, OpaqueMeshHidesMipAndTransparentOneBlends) {
    // A bright cube of raw 200 in an empty 16³ volume, seen as MIP from the front.
    Volume vol({16, 16, 16}, VoxelType::U8);
    for (int z = 6; z < 10; ++z)
        for (int y = 4; y < 12; ++y)
            for (int x = 4; x < 12; ++x) vol.SetValue(x, y, z, 200.0f);
    vol.ComputeRange();
    TransferFunction tf;
    MarchSettings ms;
    ms.mode = RenderMode::Mip;
    Camera cam = AxisCamera(8, 8, -10, false, 9, 8);
    ChannelImage plain = RenderChannel(vol, tf, ms, cam);
    const dvec4 mip = glm::dvec4(CentrePixel(plain));
    ASSERT_GT(mip.a, 0.5);

    auto render = [&](float z, float alpha) {
        Mesh quad = test::MakeQuad(0, 16, 0, 16, z);
        quad.look.color = {0.1f, 0.5f, 0.3f}, quad.look.alpha = alpha;
        EmbreeScene meshes({quad});
        return RenderChannelWithSurfaces(vol, tf, ms, cam, {&meshes, false});
    };
    // Opaque, in front of the volume: the surface alone; no sample is seen.
    ChannelImage hidden = render(-2.0f, 1.0f);
    ExpectNear(CentrePixel(hidden), HeadOn({0.1, 0.5, 0.3}, 1.0));
    EXPECT_EQ(hidden.maxValue[hidden.image.Index(4, 4)], 0.0f);
    // Opaque, inside the volume in front of the cube (z = 3): still hidden.
    ExpectNear(CentrePixel(render(3.0f, 1.0f)), HeadOn({0.1, 0.5, 0.3}, 1.0));
    // Transparent in front: hit over the MIP of the samples behind it.
    ExpectNear(CentrePixel(render(-2.0f, 0.4f)), Over(HeadOn({0.1, 0.5, 0.3}, 0.4), mip));
    // Behind the volume: the MIP over the hit.
    ExpectNear(CentrePixel(render(20.0f, 0.4f)), Over(mip, HeadOn({0.1, 0.5, 0.3}, 0.4)));
}

TEST(MeshRender, DepthIsTheAnalyticHitDistance) {
    // An opaque box in an empty volume, perspective, off-centre eye.
    Volume vol({16, 16, 16}, VoxelType::U8);
    vol.ComputeRange();
    Box box{{4, 5, 6}, {12, 11, 10}};
    Mesh m = test::MakeBox(box.lo, box.hi);
    m.look.alpha = 1.0f;
    EmbreeScene meshes({m});
    Camera cam =
        LookAtCamera({11, 6, -20}, {8, 8, 8}, {0, -1, 0}, Projection::Perspective, 30.0, 33, 31);
    MarchSettings ms;
    ms.surfaceDepth = true;
    ChannelImage img =
        RenderChannelWithSurfaces(vol, TransferFunction{}, ms, cam, {&meshes, false});
    int hitPixels = 0;
    for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
            Ray ray = cam.GenerateRay(x + 0.5, y + 0.5);
            float t0, t1;
            size_t i = img.image.Index(x, y);
            if (!IntersectBox(ray, box, &t0, &t1)) {
                EXPECT_EQ(img.image.depth[i], kInfinity);
                continue;
            }
            if (t1 - t0 < 1e-2f) continue;  // grazing an edge
            glm::dvec3 p = glm::dvec3(ray.o) + double(t0) * glm::dvec3(ray.d);
            double want = glm::dot(p - cam.position, cam.forward);
            EXPECT_NEAR(img.image.depth[i], want, 1e-4 * want) << x << "," << y;
            EXPECT_NEAR(img.surfaceDepth[i], want, 1e-4 * want) << x << "," << y;
            ++hitPixels;
        }
    EXPECT_GT(hitPixels, 50);
}

TEST(MeshRender, PixelsWithoutHitsAreTheMarchWithoutMeshes) {
    test::TempDir dir;
    Volume vol = Filled({16, 16, 16}, 90.0f);
    for (int x = 0; x < 16; ++x) vol.SetValue(x, 3, 5, 250.0f);
    vol.ComputeRange();
    // A small sphere covers the middle of the picture only.
    EmbreeScene meshes({ThroughObj(test::MakeSphere({8, 8, 8}, 3.0f), dir, "s.obj")});
    for (RenderMode mode : {RenderMode::Dvr, RenderMode::Mip}) {
        MarchSettings ms;
        ms.mode = mode;
        Camera cam = AxisCamera(8, 8, -5, false, 16, 8);
        ChannelImage with =
            RenderChannelWithSurfaces(vol, TransferFunction{}, ms, cam, {&meshes, false});
        MarchContext ctx = CommitMarch(vol, TransferFunction{}, ms, cam);
        int untouched = 0, covered = 0;
        for (int y = 0; y < 16; ++y)
            for (int x = 0; x < 16; ++x) {
                Ray ray = cam.GenerateRay(x + 0.5, y + 0.5);
                SurfaceHits hits;
                meshes.Trace(ray, cam, false, &hits);
                PixelResult plain = IntegrateRay(ray, ctx);
                glm::vec4 got = with.image.Pixel(x, y);
                if (hits.Empty()) {
                    ++untouched;
                    EXPECT_EQ(got, plain.rgba) << x << "," << y;  // bit-identical
                    EXPECT_EQ(with.image.Depth(x, y), plain.depth);
                } else {
                    ++covered;
                    EXPECT_NE(got, plain.rgba);
                }
            }
        EXPECT_GT(untouched, 100);
        EXPECT_GT(covered, 10);
    }
}

TEST(MeshRender, DepthGroupCompositesSurfacesAtTheirDepth) {
    // A depth group of the slab and an invisible (A = 0) channel equals the slab alone:
    // the closed form of the single-channel test.
    const Volume slab = Filled({16, 16, 32}, 128.0f), other = Filled({16, 16, 32}, 40.0f);
    Mesh sphere = test::MakeSphere({8.0f, 8.0f, 16.3f}, 8.0f);
    sphere.look.color = {0.2f, 0.4f, 0.6f}, sphere.look.alpha = 0.5f;
    EmbreeScene meshes({sphere});
    TransferFunction hidden = LinearTf();
    hidden.alpha = 0.0f;
    std::vector<DepthGroupChannel> group = {{&slab, LinearTf(), MarchSettings{}},
                                            {&other, hidden, MarchSettings{}}};
    ChannelImage img =
        RenderDepthGroup(group, AxisCamera(8.0f, 8.0f, -10.0f, false, 9, 8.0), {&meshes, false});
    const dvec4 s = LinearSample(128.0 / 255.0);
    const dvec4 h = HeadOn({0.2, 0.4, 0.6}, 0.5);
    ExpectNear(CentrePixel(img),
               Over(Samples(s, 8), Over(h, Over(Samples(s, 16), Over(h, Samples(s, 8))))));
}

TEST(MeshRender, OccludeOnlyKeepsAlphaAndDropsColour) {
    Volume vol({8, 8, 8}, VoxelType::U8);
    vol.ComputeRange();
    Mesh quad = test::MakeQuad(0, 8, 0, 8, 4.0f);
    quad.look.alpha = 0.6f;
    EmbreeScene meshes({quad});
    ChannelImage img =
        RenderChannelWithSurfaces(vol, TransferFunction{}, MarchSettings{},
                                  AxisCamera(4, 4, -5, false, 9, 4), {&meshes, true});
    ExpectNear(CentrePixel(img), dvec4(0, 0, 0, 0.6));
}

namespace {

class MeshProvider : public VolumeProvider {
  public:
    std::map<std::string, Volume> volumes;
    std::map<std::string, Mesh> meshes;
    const Volume &Get(const VolumeRef &ref, int) override { return volumes.at(ref.file); }
    const Mesh &GetMesh(const std::string &file) override {
        auto it = meshes.find(file);
        if (it == meshes.end()) it = meshes.emplace(file, ReadMesh(file)).first;
        return it->second;
    }
};

}  // namespace

TEST(MeshRender, SceneFileMeshesRenderRoundTripAndReportErrors) {
    test::TempDir dir;
    WriteObj(dir.Path("ball.obj"), test::MakeSphere({4, 4, 4}, 2.5f));
    std::string text = R"({"version": 1,
        "view": {"size": [9, 9], "tone": {"brightness": 1}},
        "layers": [{"channel": {"file": "vol", "alpha": 0.0}}],
        "meshes": [{"file": "ball.obj", "color": [0, 1, 0], "alpha": 1.0,
                    "transform": {"translate": [0.5, 0, 0], "scale": [1, 1, 1]}}]})";
    Scene scene = ParseScene(text, "s.json", dir.Root().string());
    ASSERT_EQ(scene.meshes.size(), 1u);
    EXPECT_EQ(scene.meshes[0].file, dir.Path("ball.obj"));
    EXPECT_FALSE(scene.meshes[0].look.fileMaterials);  // an explicit colour
    EXPECT_EQ(scene.meshes[0].transform.translate, glm::dvec3(0.5, 0, 0));
    EXPECT_EQ(ParseScene(SceneToJson(scene), "again.json", ""), scene);

    MeshProvider p;
    Volume empty({8, 8, 8}, VoxelType::U8);
    empty.ComputeRange();
    p.volumes[dir.Path("vol")] = empty;  // channel files resolve against the scene's folder
    Image img = RenderScene(scene, p);
    glm::vec4 c = img.Pixel(4, 4);
    EXPECT_GT(c.g, 0.5f);  // the green ball, lit head on (the specular term is grey)
    EXPECT_NEAR(c.r, c.b, 1e-6f);
    EXPECT_GT(c.g, c.r + 0.5f);
    EXPECT_EQ(img.Pixel(0, 0).g, 0.0f);  // outside it
    // The BVH is built once per mesh set and reused by the next frame (a movie's), and
    // rebuilt when the set changes; images are those of a fresh provider.
    const EmbreeScene *built = p.meshSceneCache.scene.get();
    ASSERT_NE(built, nullptr);
    EXPECT_EQ(RenderScene(scene, p).rgba, img.rgba);
    EXPECT_EQ(p.meshSceneCache.scene.get(), built);
    scene.meshes[0].look.color = {1, 0, 0};
    Image red = RenderScene(scene, p);
    EXPECT_NE(p.meshSceneCache.scene.get(), built);
    EXPECT_GT(red.Pixel(4, 4).r, red.Pixel(4, 4).g + 0.5f);
    MeshProvider fresh;
    fresh.volumes = p.volumes;
    EXPECT_EQ(RenderScene(scene, fresh).rgba, red.rgba);
    scene.meshes[0].visible = false;
    EXPECT_EQ(RenderScene(scene, p).Pixel(4, 4).g, 0.0f);
    EXPECT_EQ(p.meshSceneCache.scene, nullptr);

    auto error = [&](const std::string &meshJson) {
        try {
            ParseScene(R"({"version": 1, "layers": [{"channel": {"file": "v"}}], "meshes": )" +
                           meshJson + "}",
                       "bad.json", "");
        } catch (const Error &e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_NE(error(R"([{"color": [1, 0, 0]}])").find("/meshes/0/file"), std::string::npos);
    EXPECT_NE(error(R"([{"file": "a.obj", "alpha": 2}])").find("/meshes/0/alpha"),
              std::string::npos);
    EXPECT_NE(error(R"([{"file": "a.obj", "transform": {"scale": [1, 0, 1]}}])").find("scale/1"),
              std::string::npos);
    EXPECT_NE(error(R"([{"file": "a.obj", "colour": [1, 0, 0]}])").find("unknown key"),
              std::string::npos);
    EXPECT_NE(error(R"({"file": "a.obj"})").find("expected an array"), std::string::npos);
}

TEST(MeshRender, FastMarcherCompositesSurfacesExactlyAsTheReference) {
    // The packet marcher (raymarch/packet_march.h) takes DVR frames with meshes: hits are
    // composited with the reference's own step, so the image is the reference's bit for
    // bit — with transparent nested spheres, an opaque box that stops rays, hits in
    // empty space the marcher jumps over, rays that miss the volume, both projections.
    test::TempDir dir;
    PhantomSettings ps;
    ps.size = {40, 36, 28};
    ps.channels = 1;
    ps.spacing = {1.0, 1.0, 1.0};  // world = voxel units, as the meshes below
    const Volume vol = MakePhantom(ps).At(0, 0);
    Mesh outer = test::MakeSphere({20, 18, 14}, 12.0f),
         inner = test::MakeSphere({20, 18, 14}, 6.0f);
    outer.look.alpha = 0.4f, inner.look.alpha = 0.6f;
    Mesh box = test::MakeBox({2, 2, 20}, {12, 12, 26});
    box.look.alpha = 1.0f;
    EmbreeScene meshes({outer, inner, box});
    TransferFunction tf;
    tf.low = 0.1f;
    // (Fog dims the hits by their own depth, as it does the samples.)
    for (Projection proj : {Projection::Orthographic, Projection::Perspective})
        for (double az : {0.0, 35.0, 190.0})
            for (float fog : {0.0f, 0.8f}) {
                CameraSettings cs;
                cs.projection = proj;
                cs.angles = {az, 20.0, 0.0};
                cs.zoom = 0.8;
                Camera cam = OrbitCamera(vol.WorldBounds(), cs, 48, 40);
                MarchSettings ms;
                ms.surfaceDepth = true;
                ms.fog = fog;
                ChannelImage fast = RenderChannelWithSurfaces(vol, tf, ms, cam, {&meshes, false});
                ms.reference = true;
                ChannelImage ref = RenderChannelWithSurfaces(vol, tf, ms, cam, {&meshes, false});
                ASSERT_EQ(fast.image.rgba.size(), ref.image.rgba.size());
                EXPECT_EQ(0, std::memcmp(fast.image.rgba.data(), ref.image.rgba.data(),
                                         ref.image.rgba.size() * 4))
                    << int(proj) << " az " << az << " fog " << fog;
                EXPECT_EQ(0, std::memcmp(fast.image.depth.data(), ref.image.depth.data(),
                                         ref.image.depth.size() * 4));
                EXPECT_EQ(0, std::memcmp(fast.surfaceDepth.data(), ref.surfaceDepth.data(),
                                         ref.surfaceDepth.size() * 4));
                // The meshes are in the picture: the centre pixel is not the plain march.
                ChannelImage plain = RenderChannel(vol, tf, ms, cam);
                EXPECT_NE(fast.image.Pixel(24, 20), plain.image.Pixel(24, 20));
            }
}

TEST(MeshRender, DepthGroupPacketsEqualTheReference) {
    // Depth groups in DVR go to the packet marcher (raymarch/packet_march.h): three
    // channels of a phantom sampled at shared positions, composited in list order per step,
    // with and without meshes, both projections — the reference's image bit for bit.
    test::TempDir dir;
    PhantomSettings ps;
    ps.size = {40, 36, 28};
    ps.channels = 3;
    ps.spacing = {1.0, 1.0, 1.0};
    const Dataset ds = MakePhantom(ps);
    EmbreeScene meshes({test::MakeSphere({20, 18, 14}, 9.0f)});
    std::vector<DepthGroupChannel> group;
    for (int c = 0; c < 3; ++c) {
        DepthGroupChannel ch;
        ch.volume = &ds.At(c, 0);
        ch.tf.low = 0.08f + 0.02f * float(c);
        ch.tf.color = glm::vec3(c == 0, c == 1, c == 2);
        ch.tf.sampleRate = c == 1 ? 2.0f : 1.0f;  // the group marches at the highest rate
        ch.settings.surfaceDepth = c == 2;
        group.push_back(ch);
    }
    for (Projection proj : {Projection::Orthographic, Projection::Perspective})
        for (bool withMesh : {false, true}) {
            CameraSettings cs;
            cs.projection = proj;
            cs.angles = {30.0, 20.0, 0.0};
            Camera cam = OrbitCamera(ds.At(0, 0).WorldBounds(), cs, 44, 40);
            SurfaceLayer layer = withMesh ? SurfaceLayer{&meshes, false} : SurfaceLayer{};
            ChannelImage fast = RenderDepthGroup(group, cam, layer);
            std::vector<DepthGroupChannel> ref = group;
            for (DepthGroupChannel &ch : ref) ch.settings.reference = true;
            ChannelImage slow = RenderDepthGroup(ref, cam, layer);
            ASSERT_EQ(fast.image.rgba.size(), slow.image.rgba.size());
            EXPECT_EQ(0, std::memcmp(fast.image.rgba.data(), slow.image.rgba.data(),
                                     slow.image.rgba.size() * 4))
                << int(proj) << " mesh " << withMesh;
            EXPECT_EQ(0, std::memcmp(fast.image.depth.data(), slow.image.depth.data(),
                                     slow.image.depth.size() * 4));
            ASSERT_EQ(fast.surfaceDepth.size(), slow.surfaceDepth.size());
            EXPECT_EQ(0, std::memcmp(fast.surfaceDepth.data(), slow.surfaceDepth.data(),
                                     slow.surfaceDepth.size() * 4));
            EXPECT_GT(fast.image.Pixel(22, 20).a, 0.0f);  // not an empty picture
        }
}
