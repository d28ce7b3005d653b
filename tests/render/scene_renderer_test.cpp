// Multi-channel scenes (spec section 6): composite is the sum of the channels rendered
// alone, layered is "over" in layer order, and depth mode keeps the true spatial order
// from both sides where layered order cannot (the paper's Figure 6 dilemma).
#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/phantom.h"
#include "imagespace/composite.h"
#include "raymarch/render.h"
#include "render/scene_renderer.h"

using namespace fluoray;

namespace {

class MemoryProvider : public VolumeProvider {
  public:
    std::map<std::string, std::vector<Volume>> files;
    const Volume &Get(const VolumeRef &ref, int) override {
        return files.at(ref.file).at(ref.channel);
    }
};

// Two channels on one grid: "front" fills z < nz/2, "back" fills z ≥ nz/2.
MemoryProvider Halves() {
    MemoryProvider p;
    glm::ivec3 n(8, 8, 8);
    Volume a(n, VoxelType::U8), b(n, VoxelType::U8);
    for (int z = 0; z < n.z; ++z)
        for (int y = 0; y < n.y; ++y)
            for (int x = 0; x < n.x; ++x) (z < n.z / 2 ? a : b).SetValue(x, y, z, 230);
    a.ComputeRange();
    b.ComputeRange();
    p.files["halves"] = {a, b};
    return p;
}

Channel MakeChannel(int index, glm::vec3 color) {
    Channel c;
    c.source = VolumeRef{"halves", index, -1};
    c.tf.color = color;
    c.tf.alpha = 1.0f;
    return c;
}

// A scene whose view pass leaves rgb alone: Γ = 1, B = 1, H = 0, black background.
Scene BaseScene(GroupMode groupMode, double azimuth) {
    Scene s;
    s.width = s.height = 8;
    s.viewTone = ToneParams{};
    s.camera.settings.angles.azimuth = azimuth;
    Group g;
    g.mode = groupMode;
    g.channels = {MakeChannel(0, {1, 0, 0}), MakeChannel(1, {0, 1, 0})};
    s.layers.push_back(g);
    return s;
}

glm::vec4 Centre(const Image &img) {
    return img.Pixel(img.width / 2, img.height / 2);
}

}  // namespace

TEST(RenderScene, CompositeIsSumOfChannelsAlone) {
    PhantomSettings ps;
    ps.size = {32, 28, 16};
    ps.channels = 2;
    Dataset ds = MakePhantom(ps);
    MemoryProvider p;
    p.files["ph"] = ds.volumes;
    Scene s;
    s.width = 40, s.height = 36;
    s.viewTone = ToneParams{};
    s.camera.settings.angles = {20, 10, 0};
    Group g;
    for (int c = 0; c < 2; ++c) {
        Channel ch;
        ch.source = VolumeRef{"ph", c, -1};
        ch.tf.color = DefaultChannelColor(c, 2);
        g.channels.push_back(ch);
    }
    s.layers = {g};
    Image both = RenderScene(s, p);
    Scene one = s, two = s;
    one.layers[0].channels = {g.channels[0]};
    two.layers[0].channels = {g.channels[1]};
    Image a = RenderScene(one, p), b = RenderScene(two, p);
    for (size_t i = 0; i < both.PixelCount(); ++i)
        for (int c = 0; c < 3; ++c)
            ASSERT_NEAR(both.rgba[i * 4 + c], a.rgba[i * 4 + c] + b.rgba[i * 4 + c], 1e-6);
}

TEST(RenderScene, LayeredIsOverInLayerOrder) {
    MemoryProvider p = Halves();
    Scene s = BaseScene(GroupMode::Layered, 0.0);
    Image layered = RenderScene(s, p);
    Camera cam = SceneCameraFor(s, p.files["halves"][0].WorldBounds());
    MarchSettings ms;
    ChannelImage a = RenderChannel(p.files["halves"][0], s.layers[0].channels[0].tf, ms, cam);
    ChannelImage b = RenderChannel(p.files["halves"][1], s.layers[0].channels[1].tf, ms, cam);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) {
            glm::vec4 fa = a.image.Pixel(x, y), fb = b.image.Pixel(x, y);
            glm::vec4 want = fa + (1.0f - fa.a) * fb;
            glm::vec4 got = layered.Pixel(x, y);
            for (int c = 0; c < 3; ++c) ASSERT_NEAR(got[c], want[c], 1e-6);
        }
}

TEST(RenderScene, DepthModeKeepsSpatialOrderFromBothSides) {
    MemoryProvider p = Halves();
    // Front view (z = 0 nearest): the red channel (z < 4) is in front.
    glm::vec4 front = Centre(RenderScene(BaseScene(GroupMode::Depth, 0.0), p));
    EXPECT_GT(front.r, 4.0f * front.g);
    // Back view: the green channel (z ≥ 4) is now in front.
    glm::vec4 back = Centre(RenderScene(BaseScene(GroupMode::Depth, 180.0), p));
    EXPECT_GT(back.g, 4.0f * back.r);
    // Layered order puts red over green whatever the view: right from the front, wrong
    // from the back. That is the dilemma depth mode resolves.
    glm::vec4 layeredBack = Centre(RenderScene(BaseScene(GroupMode::Layered, 180.0), p));
    EXPECT_GT(layeredBack.r, 4.0f * layeredBack.g);
}

TEST(RenderScene, DepthGroupInsideLayeredView) {
    // Layer 0: a depth group of the two halves; layer 1: a bare channel (blue) behind it.
    MemoryProvider p = Halves();
    Scene s = BaseScene(GroupMode::Depth, 180.0);
    s.mode = GroupMode::Layered;
    Group bare;
    bare.bareChannel = true;
    bare.channels = {MakeChannel(0, {0, 0, 1})};
    s.layers.push_back(bare);
    glm::vec4 c = Centre(RenderScene(s, p));
    // The depth group is in front (layer order) and is itself ordered by depth: from the
    // back its green half leads; the blue layer shows only through what is left.
    EXPECT_GT(c.g, c.r);
    EXPECT_GT(c.g, c.b);
    Scene only = BaseScene(GroupMode::Depth, 180.0);
    glm::vec4 g = Centre(RenderScene(only, p));
    EXPECT_NEAR(c.g, g.g, 1e-6);  // over with a back layer leaves the front colour
    EXPECT_GE(c.b, 0.0f);
}

TEST(RenderScene, DepthGroupNeedsSharedGrid) {
    MemoryProvider p = Halves();
    p.files["other"] = {Volume({4, 4, 4}, VoxelType::U8)};
    Scene s = BaseScene(GroupMode::Depth, 0.0);
    s.layers[0].channels[1].source = VolumeRef{"other", 0, -1};
    EXPECT_THROW(RenderScene(s, p), Error);
}

TEST(RenderScene, LinkedParametersFollowFirstChannel) {
    Scene s = BaseScene(GroupMode::Composite, 0.0);
    s.layers[0].channels[0].tf.alpha = 0.3f;
    s.layers[0].channels[1].tf.alpha = 0.9f;
    s.layers[0].channels[1].tf.gamma3d = 2.0f;
    s.layers[0].links = {"alpha"};
    ApplyLinks(s);
    EXPECT_EQ(s.layers[0].channels[1].tf.alpha, 0.3f);
    EXPECT_EQ(s.layers[0].channels[1].tf.gamma3d, 2.0f);  // not linked
}
