// Analytic truths of the reference marcher: the orthographic axis-aligned MIP is the
// maximum projection, a homogeneous slab has the closed-form compositing integral, and
// the image does not depend on the thread count.
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "core/parallel.h"
#include "core/phantom.h"
#include "raymarch/fast_march.h"
#include "raymarch/render.h"

using namespace fluoray;

namespace {

// A u16 volume of deterministic pseudo-random values.
Volume RandomVolume(glm::ivec3 size, glm::dvec3 spacing) {
    Volume v(size, VoxelType::U16, spacing);
    for (int z = 0; z < size.z; ++z)
        for (int y = 0; y < size.y; ++y)
            for (int x = 0; x < size.x; ++x)
                v.SetValue(x, y, z, std::floor(HashUniform(3, v.Index(x, y, z)) * 3000.0f));
    v.ComputeRange();
    return v;
}

Camera FrontCamera(const Volume &v, bool perspective = false) {
    CameraSettings cs;
    if (perspective) cs.projection = Projection::Perspective;
    return OrbitCamera(v.WorldBounds(), cs, v.size.x, v.size.y);
}

}  // namespace

TEST(RenderChannel, OrthographicFrontMipIsMaximumProjection) {
    // Anisotropic spacing (0.5, 0.5, 2) and sample rate 1: every voxel column is sampled
    // once per voxel centre, so the nearest-neighbour MIP is the spec's MIP value of the
    // column maximum: t = (max/M)^(1/γ3) (s = 65535/M, offset 1), alpha = t, colour
    // C·t·t (p = 1, A = 1 forced, k = 1).
    Volume vol = RandomVolume({24, 20, 9}, {0.5, 0.5, 2.0});
    TransferFunction tf;
    tf.sampleRate = 1.0f;
    tf.color = {1.0f, 0.5f, 0.25f};
    MarchSettings ms;
    ms.mode = RenderMode::Mip;
    ms.interpolation = Interpolation::Nearest;
    ChannelImage img = RenderChannel(vol, tf, ms, FrontCamera(vol));
    const float M = MaxValue(vol);
    for (int y = 0; y < vol.size.y; ++y)
        for (int x = 0; x < vol.size.x; ++x) {
            float m = 0.0f;
            for (int z = 0; z < vol.size.z; ++z) m = std::max(m, vol.Value(x, y, z));
            float t = std::pow(std::min(m / M, 0.9999f), 1.0f / 0.7f);
            glm::vec4 p = img.image.Pixel(x, y);
            ASSERT_NEAR(p.a, t, 2e-6) << x << "," << y;
            ASSERT_NEAR(p.r, t * t, 2e-6);
            ASSERT_NEAR(p.g, 0.5f * t * t, 2e-6);
            ASSERT_NEAR(p.b, 0.25f * t * t, 2e-6);
            ASSERT_NEAR(img.maxValue[img.image.Index(x, y)], t, 2e-6);
        }
}

TEST(RenderChannel, HomogeneousSlabMatchesClosedForm) {
    // A slab of constant value q, nz voxels deep. Per sample a = A·α_s with
    // α_s = 1 − (1 − t)^(1/r); n = nz·r samples; front-to-back over gives
    //   alpha = 1 − (1 − a)^n,   rgb = C·t·(1 − (1 − a)^n)   (each sample: C·t·a).
    for (float rate : {1.0f, 2.0f, 0.5f}) {
        for (double dz : {1.0, 3.0}) {
            const int nz = 12;
            Volume vol({8, 8, nz}, VoxelType::U8, {1.0, 1.0, dz});
            std::fill(vol.bytes.begin(), vol.bytes.end(), std::byte{90});
            vol.ComputeRange();
            TransferFunction tf;
            tf.sampleRate = rate;
            tf.color = {0.2f, 1.0f, 0.6f};
            MarchSettings ms;
            ms.earlyTermination = 2.0f;  // exact integral
            ChannelImage img = RenderChannel(vol, tf, ms, FrontCamera(vol));
            double t = std::pow(90.0 / 255.0, 1.0 / 0.7);
            double as = 1.0 - std::pow(1.0 - t, 1.0 / rate);
            double a = 0.7 * as;
            double n = nz * rate;
            double alpha = 1.0 - std::pow(1.0 - a, n);
            glm::vec4 p = img.image.Pixel(3, 4);
            EXPECT_NEAR(p.a, alpha, 1e-5) << "rate " << rate << " dz " << dz;
            EXPECT_NEAR(p.g, t * alpha, 1e-5);
            EXPECT_NEAR(p.r, 0.2 * t * alpha, 1e-5);
            // The opacity a voxel contributes does not depend on its size in microns,
            // nor (up to the sample count) on the sample rate: 1 − (1 − A α_s)^(nz r).
        }
    }
}

TEST(RenderChannel, DvrDepthIsWhereAlphaPassesHalf) {
    // Opaque-ish slab from z = 4 to the back: the first sample inside makes alpha > 0.5,
    // so depth = eye depth of that sample's centre.
    Volume vol({4, 4, 10}, VoxelType::U8, {1.0, 1.0, 1.0});
    for (int z = 4; z < 10; ++z)
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 4; ++x) vol.SetValue(x, y, z, 255);
    vol.ComputeRange();
    TransferFunction tf;
    tf.alpha = 1.0f;
    tf.sampleRate = 1.0f;
    MarchSettings ms;
    ms.interpolation = Interpolation::Nearest;
    Camera cam = FrontCamera(vol);
    ChannelImage img = RenderChannel(vol, tf, ms, cam);
    // Sample at voxel z = 4 has its centre at world z = 4.5.
    EXPECT_NEAR(img.image.Depth(1, 1), cam.Depth({2.0f, 2.0f, 4.5f}), 1e-4);
    EXPECT_GT(img.image.Pixel(1, 1).a, 0.99f);
}

TEST(RenderChannel, EmptyPixelsHaveInfiniteDepth) {
    Volume vol({6, 6, 6}, VoxelType::U8);
    vol.ComputeRange();
    CameraSettings cs;
    cs.zoom = 0.5;  // the volume covers the middle half; corners see nothing
    Camera cam = OrbitCamera(vol.WorldBounds(), cs, 12, 12);
    for (RenderMode mode : {RenderMode::Dvr, RenderMode::Mip}) {
        MarchSettings ms;
        ms.mode = mode;
        ChannelImage img = RenderChannel(vol, TransferFunction{}, ms, cam);
        EXPECT_TRUE(std::isinf(img.image.Depth(0, 0)));
        EXPECT_EQ(img.image.Pixel(0, 0).a, 0.0f);
    }
}

TEST(RenderChannel, BitIdenticalForAnyThreadCount) {
    PhantomSettings ps;
    ps.size = {48, 40, 24};
    ps.channels = 2;
    Dataset ds = MakePhantom(ps);
    CameraSettings cs;
    cs.angles = {30.0, 20.0, 5.0};
    cs.projection = Projection::Perspective;
    cs.zoom = 1.4;
    Camera cam = OrbitCamera(ds.volumes[1].WorldBounds(), cs, 64, 48);
    TransferFunction tf;
    tf.shading = true;
    tf.boundary = 0.05f;
    for (RenderMode mode : {RenderMode::Dvr, RenderMode::Mip, RenderMode::Cmip}) {
        MarchSettings ms;
        ms.mode = mode;
        ms.surfaceDepth = true;
        SetThreadCount(1);
        ChannelImage a = RenderChannel(ds.volumes[1], tf, ms, cam);
        SetThreadCount(2);
        ChannelImage b = RenderChannel(ds.volumes[1], tf, ms, cam);
        SetThreadCount(0);
        ASSERT_EQ(a.image.rgba.size(), b.image.rgba.size());
        EXPECT_EQ(0, std::memcmp(a.image.rgba.data(), b.image.rgba.data(),
                                 a.image.rgba.size() * sizeof(float)));
        EXPECT_EQ(0, std::memcmp(a.image.depth.data(), b.image.depth.data(),
                                 a.image.depth.size() * sizeof(float)));
        EXPECT_EQ(a.attribute, b.attribute);
        EXPECT_EQ(a.surfaceDepth, b.surfaceDepth);
    }
}

TEST(RenderChannel, CmipCarriesAttributeOfBrightestSample) {
    // One bright voxel per column at a known z: with the z source and range [0, 1],
    // u = 1 − (z + ½)/nz ([C] uses 1 − coord).
    Volume vol({5, 5, 8}, VoxelType::U8);
    for (int y = 0; y < 5; ++y)
        for (int x = 0; x < 5; ++x) {
            for (int z = 0; z < 8; ++z) vol.SetValue(x, y, z, 20);
            vol.SetValue(x, y, (x + y) % 8, 200);
        }
    vol.ComputeRange();
    TransferFunction tf;
    tf.sampleRate = 1.0f;
    MarchSettings ms;
    ms.mode = RenderMode::Cmip;
    ms.interpolation = Interpolation::Nearest;
    ms.colormapSource = ColormapSource::Z;
    ChannelImage img = RenderChannel(vol, tf, ms, FrontCamera(vol));
    for (int y = 0; y < 5; ++y)
        for (int x = 0; x < 5; ++x) {
            float z = float((x + y) % 8);
            EXPECT_NEAR(img.attribute[img.image.Index(x, y)], 1.0f - (z + 0.5f) / 8.0f, 1e-6);
            // White MIP with γ = 1, offset 1: t = 200/255.
            EXPECT_NEAR(img.maxValue[img.image.Index(x, y)], 200.0f / 255.0f, 1e-6);
        }
}

TEST(RenderChannel, BorrowedVoxelsRenderTheSameImage) {
    // A volume whose voxels are borrowed from another volume's memory (VoxelBuffer::Borrow,
    // as the Python module borrows NumPy arrays) marches to the same image bit for bit.
    Volume owned = RandomVolume({21, 17, 11}, {0.5, 0.6, 1.5});
    Volume borrowed = owned;
    borrowed.bytes = VoxelBuffer::Borrow(owned.bytes.data(), owned.bytes.size(), nullptr);
    ASSERT_EQ(borrowed.bytes.data(), owned.bytes.data());
    TransferFunction tf;
    for (RenderMode mode : {RenderMode::Dvr, RenderMode::Mip}) {
        MarchSettings ms;
        ms.mode = mode;
        for (bool fast : {false, true}) {
            const Camera cam = FrontCamera(owned, true);
            ChannelImage a =
                fast ? RenderChannelFast(owned, tf, ms, cam) : RenderChannel(owned, tf, ms, cam);
            ChannelImage b = fast ? RenderChannelFast(borrowed, tf, ms, cam)
                                  : RenderChannel(borrowed, tf, ms, cam);
            ASSERT_EQ(a.image.rgba.size(), b.image.rgba.size());
            EXPECT_EQ(std::memcmp(a.image.rgba.data(), b.image.rgba.data(),
                                  a.image.rgba.size() * sizeof(float)),
                      0)
                << "fast " << fast;
        }
    }
}
