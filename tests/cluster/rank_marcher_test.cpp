// Frames marched across the job's ranks (cluster/rank_marcher.h) against the same scene
// rendered in one process (every rank renders that reference itself), with every brick
// face crossed by the phantom's structures: the relayed marches (DVR, depth groups,
// meshes) and MIP equal one process on every float, colour and depth; the bar for
// DVR is 1e-5 per component. IceT's "over" of bricks marched at once is shown to miss it
// where rays terminate early, and to miss the depth output.
#include "cluster/rank_marcher.h"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "api/dataset_provider.h"
#include "api/default_scene.h"
#include "cluster/mpi_job.h"
#include "core/phantom.h"
#include "raymarch/depth_group.h"
#include "raymarch/embree_scene.h"
#include "raymarch/render.h"
#include "raymarch/surface_render.h"
#include "render/mesh_test_util.h"
#include "render/scene_renderer.h"

namespace fluoray::cluster {
namespace {

// A small 2-channel phantom: nuclei and filaments cross every face of a k-d split.
class RanksRender : public testing::Test {
  protected:
    void SetUp() override {
        PhantomSettings ps;
        ps.size = {32, 24, 40};  // z longest: the first cut is across the rays
        ps.spacing = {1.0, 1.0, 1.0};
        ps.channels = 2;
        ps.nuclei = 6;
        ps.filaments = 6;
        ps.spots = 0;
        Dataset d = MakePhantom(ps);
        info_ = d.info;
        provider_.Add("phantom", std::move(d));
        scene_ = DefaultScene({"phantom"}, {info_});
        scene_.width = 32, scene_.height = 24;  // pixel centres on voxel centres
        for (Group &g : scene_.layers)
            for (Channel &c : g.channels) c.tf.alpha = 0.25f;  // no ray reaches alpha 0.999
    }

    // The scene in one process and across the job's ranks; compared on rank 0.
    void ExpectSame(const Scene &scene, float tolerance) {
        const Image one = RenderScene(scene, provider_);
        RankMarcher marcher(*CurrentJob());
        RenderOptions options;
        options.marcher = &marcher;
        const Image many = RenderScene(scene, provider_, options);
        if (CurrentJob()->Rank() != 0) return;
        ASSERT_EQ(one.rgba.size(), many.rgba.size());
        float worst = 0.0f;
        for (size_t i = 0; i < one.rgba.size(); ++i)
            worst = std::max(worst, std::fabs(one.rgba[i] - many.rgba[i]));
        EXPECT_LE(worst, tolerance);
        if (tolerance == 0.0f)
            for (size_t i = 0; i < one.rgba.size(); ++i)
                ASSERT_EQ(one.rgba[i], many.rgba[i]) << "component " << i;
        // The depth output (an EXR's Z) is one process's exactly.
        ASSERT_EQ(one.depth.size(), many.depth.size());
        for (size_t i = 0; i < one.depth.size(); ++i)
            ASSERT_EQ(one.depth[i], many.depth[i]) << "depth of pixel " << i;
    }

    DatasetInfo info_;
    DatasetProvider provider_;
    Scene scene_;
};

TEST_F(RanksRender, DvrFrontOrthographic) {
    ExpectSame(scene_, 0.0f);
}

TEST_F(RanksRender, OpaqueDvrAndDepthGroupAreExact) {
    for (Group &g : scene_.layers)
        for (Channel &c : g.channels) c.tf.alpha = 1.0f;
    scene_.camera.settings.angles.azimuth = 30.0;
    ExpectSame(scene_, 0.0f);
    scene_.mode = GroupMode::Depth;
    ExpectSame(scene_, 0.0f);
}

TEST_F(RanksRender, MipIsExact) {
    for (Group &g : scene_.layers)
        for (Channel &c : g.channels) c.mode = RenderMode::Mip;
    ExpectSame(scene_, 0.0f);
}

TEST_F(RanksRender, TwoChannelsInDepthMode) {
    scene_.mode = GroupMode::Depth;
    ExpectSame(scene_, 0.0f);
}

TEST_F(RanksRender, DvrTurnedOrthographic) {
    scene_.camera.settings.angles.azimuth = 35.0;
    scene_.camera.settings.angles.elevation = -20.0;
    ExpectSame(scene_, 0.0f);
}

TEST_F(RanksRender, DvrPerspective) {
    scene_.camera.settings.projection = Projection::Perspective;
    scene_.camera.settings.fovYDeg = 40.0;
    scene_.camera.settings.angles.azimuth = -25.0;
    scene_.camera.settings.zoom = 1.3;
    ExpectSame(scene_, 0.0f);
}

TEST_F(RanksRender, MipPerspectiveIsExact) {
    for (Group &g : scene_.layers)
        for (Channel &c : g.channels) c.mode = RenderMode::Mip;
    scene_.camera.settings.projection = Projection::Perspective;
    scene_.camera.settings.angles.elevation = 30.0;
    ExpectSame(scene_, 0.0f);
}

TEST_F(RanksRender, ShadowShadingAndToneMapRunAfterCompositing) {
    for (Group &g : scene_.layers) {
        g.tone.equalize = glm::vec3(0.4f);
        for (Channel &c : g.channels) {
            c.shadow.enabled = true;
            c.tf.shading = true;
        }
    }
    scene_.camera.settings.angles.azimuth = 20.0;
    ExpectSame(scene_, 0.0f);
}

// A bright ball centred where the first cut of every split lies (the middle of z, the
// longest axis) and on the later cuts' planes too: marched in parts and composited, it
// must be the ball one process marches, with no line where bricks meet.
TEST_F(RanksRender, BallAcrossBrickFacesHasNoSeam) {
    Dataset d;
    d.info = info_;
    d.info.channels = 1;
    d.info.type = VoxelType::U8;
    d.info.channelInfo.resize(1);
    Volume v({32, 24, 40}, VoxelType::U8);
    for (int z = 0; z < 40; ++z)
        for (int y = 0; y < 24; ++y)
            for (int x = 0; x < 32; ++x) {
                const glm::vec3 q = (glm::vec3(x, y, z) + 0.5f) - glm::vec3(16, 12, 20);
                v.SetValue(x, y, z, glm::length(q) < 9.0f ? 200.0f : 0.0f);
            }
    v.ComputeRange();
    d.volumes.push_back(std::move(v));
    provider_.Add("ball", std::move(d));
    Scene scene = DefaultScene({"ball"}, {provider_.Info("ball")});
    scene.width = 48, scene.height = 36;
    for (Group &g : scene.layers)
        for (Channel &c : g.channels) c.tf.alpha = 0.2f;
    scene.camera.settings.angles.azimuth = 10.0;
    scene.camera.settings.angles.elevation = 8.0;
    ExpectSame(scene, 0.0f);
}

// One channel marched across the ranks (RankMarcher::March) against the march in one
// process, every float of the channel image compared.
class RanksMarch : public testing::Test {
  protected:
    // Blobs over noise (u8): structure across every brick face, rays of every opacity.
    void SetUp() override {
        const glm::ivec3 size{32, 24, 40};
        volume_ = Volume(size, VoxelType::U8);
        for (int z = 0; z < size.z; ++z)
            for (int y = 0; y < size.y; ++y)
                for (int x = 0; x < size.x; ++x) {
                    const glm::vec3 q = (glm::vec3(x, y, z) + 0.5f) / glm::vec3(size) - 0.5f;
                    const float blob = std::exp(-10.0f * glm::dot(q, q)) +
                                       0.6f * std::exp(-40.0f * glm::dot(q - 0.25f, q - 0.25f));
                    const float n = HashUniform(7, volume_.Index(x, y, z));
                    volume_.SetValue(x, y, z,
                                     std::floor(250.0f * std::min(1.0f, 0.8f * blob + 0.2f * n)));
                }
        volume_.ComputeRange();
        camera_ = Turned(30.0, -15.0, Projection::Orthographic);
    }
    Camera Turned(double azimuth, double elevation, Projection projection) const {
        CameraSettings cs;
        cs.angles.azimuth = azimuth;
        cs.angles.elevation = elevation;
        cs.projection = projection;
        return OrbitCamera(volume_.WorldBounds(), cs, 40, 32);
    }
    static bool Rank0() { return CurrentJob()->Rank() == 0; }
    static void ExpectSameFloats(const std::vector<float> &a, const std::vector<float> &b,
                                 const char *what) {
        ASSERT_EQ(a.size(), b.size()) << what;
        for (size_t i = 0; i < a.size(); ++i)
            ASSERT_TRUE(a[i] == b[i] || (std::isnan(a[i]) && std::isnan(b[i])))
                << what << "[" << i << "]: " << a[i] << " one process, " << b[i] << " ranks";
    }
    static void ExpectSameImage(const ChannelImage &one, const ChannelImage &many) {
        ExpectSameFloats(one.image.rgba, many.image.rgba, "rgba");
        ExpectSameFloats(one.image.depth, many.image.depth, "depth");
        ExpectSameFloats(one.maxValue, many.maxValue, "maxValue");
        ExpectSameFloats(one.attribute, many.attribute, "attribute");
        ExpectSameFloats(one.surfaceDepth, many.surfaceDepth, "surfaceDepth");
    }
    Volume volume_;
    Camera camera_;
};

// An opaque transfer function: one process stops most rays at alpha 0.999. The relay is
// exact; IceT's over of bricks marched to the end (early termination off) is not within
// 1e-5, which is what the relay is for.
TEST_F(RanksMarch, OpaqueDvrIsExact) {
    TransferFunction tf;
    tf.alpha = 1.0f;
    tf.gamma3d = 2.0f;
    MarchSettings ms;
    ms.surfaceDepth = true;
    for (Projection projection : {Projection::Orthographic, Projection::Perspective}) {
        const Camera camera = Turned(30.0, -15.0, projection);
        const ChannelImage one = RenderChannel(volume_, tf, ms, camera);
        RankMarcher relay(*CurrentJob());
        const ChannelImage many = relay.March(volume_, tf, ms, camera, {});
        RankMarcher icet(*CurrentJob(), {}, DvrComposite::IceT);
        const ChannelImage over = icet.March(volume_, tf, ms, camera, {});
        if (!Rank0()) continue;
        size_t stopped = 0;
        for (size_t p = 0; p < one.image.PixelCount(); ++p)
            stopped += one.image.rgba[p * 4 + 3] >= ms.earlyTermination;
        EXPECT_GT(stopped, one.image.PixelCount() / 4) << "the transfer function is not opaque";
        ExpectSameImage(one, many);
        float worst = 0.0f;
        for (size_t i = 0; i < one.image.rgba.size(); ++i)
            worst = std::max(worst, std::fabs(one.image.rgba[i] - over.image.rgba[i]));
        EXPECT_GT(worst, 1e-5f) << "IceT's over met 1e-5 with rays stopped early";
    }
}

// A translucent one: no single brick reaches alpha ½ on many rays that the whole march
// does; the relay's depth output is one process's, IceT's nearest brick's is not (with
// more than one rank).
TEST_F(RanksMarch, DvrDepthIsOneProcessDepth) {
    TransferFunction tf;
    tf.alpha = 0.12f;
    MarchSettings ms;
    const ChannelImage one = RenderChannel(volume_, tf, ms, camera_);
    RankMarcher relay(*CurrentJob());
    const ChannelImage many = relay.March(volume_, tf, ms, camera_, {});
    RankMarcher icet(*CurrentJob(), {}, DvrComposite::IceT);
    const ChannelImage over = icet.March(volume_, tf, ms, camera_, {});
    if (!Rank0()) return;
    ExpectSameImage(one, many);
    size_t placed = 0, missed = 0;
    for (size_t p = 0; p < one.image.PixelCount(); ++p) {
        placed += one.image.depth[p] != kInfinity;
        missed += one.image.depth[p] != over.image.depth[p];
    }
    EXPECT_GT(placed, one.image.PixelCount() / 8);
    if (CurrentJob()->Size() > 1) EXPECT_GT(missed, 0u) << "no depth needed two bricks";
}

// Meshes: every rank traces the mesh itself and the rank owning the first sample behind a
// hit composites it, so the hits land between the same samples as in one process. A
// translucent sphere crossing the brick faces, in DVR and MIP, both projections.
TEST_F(RanksMarch, MeshesAreExact) {
    Mesh sphere = test::MakeSphere({16.0f, 12.0f, 20.0f}, 9.0f);
    sphere.look.alpha = 0.6f;
    const EmbreeScene meshes({sphere});
    const SurfaceLayer layer{&meshes};
    TransferFunction tf;
    tf.alpha = 0.6f;
    for (RenderMode mode : {RenderMode::Dvr, RenderMode::Mip})
        for (Projection projection : {Projection::Orthographic, Projection::Perspective}) {
            MarchSettings ms;
            ms.mode = mode;
            const Camera camera = Turned(-40.0, 20.0, projection);
            const ChannelImage one = RenderChannelWithSurfaces(volume_, tf, ms, camera, layer);
            RankMarcher relay(*CurrentJob());
            const ChannelImage many = relay.March(volume_, tf, ms, camera, layer);
            if (!Rank0()) continue;
            const ChannelImage plain = RenderChannel(volume_, tf, ms, camera);
            EXPECT_NE(one.image.rgba, plain.image.rgba) << "the mesh is not in the picture";
            ExpectSameImage(one, many);
        }
    // A depth group of two channels (the volume and its inverse) with the mesh, DVR and MIP.
    Volume inverse = volume_;
    for (int z = 0; z < volume_.size.z; ++z)
        for (int y = 0; y < volume_.size.y; ++y)
            for (int x = 0; x < volume_.size.x; ++x)
                inverse.SetValue(x, y, z, 255.0f - volume_.Value(x, y, z));
    inverse.ComputeRange();
    for (RenderMode mode : {RenderMode::Dvr, RenderMode::Mip}) {
        std::vector<DepthGroupChannel> group(2);
        group[0].volume = &volume_, group[1].volume = &inverse;
        for (DepthGroupChannel &c : group) {
            c.tf.alpha = 0.3f;
            c.settings.mode = mode;
        }
        group[1].tf.color = glm::vec3(1.0f, 0.0f, 0.5f);
        const Camera camera = Turned(60.0, 10.0, Projection::Perspective);
        const ChannelImage one = RenderDepthGroup(group, camera, layer);
        RankMarcher relay(*CurrentJob());
        const ChannelImage many = relay.MarchDepthGroup(group, camera, layer);
        if (Rank0()) ExpectSameImage(one, many);
    }
}

}  // namespace
}  // namespace fluoray::cluster
