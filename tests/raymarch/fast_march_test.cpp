// The fast marcher against the reference: the same image in every mode the reference
// has, for every voxel type, interpolation, projection and SIMD target, on volumes of any
// shape; and the pieces it is made of (the macrocell grid, the curve's x^e).
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include <gtest/gtest.h>

#include "core/parallel.h"
#include "core/phantom.h"
#include "core/pow.h"
#include "raymarch/depth_group.h"
#include "raymarch/empty_space.h"
#include "raymarch/fast_march.h"
#include "raymarch/for_each_target.h"
#include "raymarch/packet_march.h"
#include "raymarch/render.h"
#include "raymarch/simd_sample.h"

using namespace fluoray;

namespace {

// A phantom channel converted to the requested voxel type (u16 values scaled to u8,
// f32 kept as the raw u16 values so the f32 normalisation is exercised too).
Volume TestVolume(VoxelType type, glm::ivec3 size = {37, 30, 21}, int channel = 1) {
    PhantomSettings ps;
    ps.size = size;
    ps.spacing = {0.5, 0.5, 1.2};
    ps.channels = channel + 1;
    ps.nuclei = 4, ps.filaments = 8, ps.spots = 40;
    Dataset ds = MakePhantom(ps);
    const Volume &src = ds.volumes[channel];
    if (type == VoxelType::U16) return src;
    Volume v(size, type, src.spacing);
    for (int z = 0; z < size.z; ++z)
        for (int y = 0; y < size.y; ++y)
            for (int x = 0; x < size.x; ++x) {
                float value = src.Value(x, y, z);
                v.SetValue(x, y, z,
                           type == VoxelType::U8 ? std::floor(value / 4095.0f * 255.0f)
                                                 : value * 0.37f - 20.0f);
            }
    v.ComputeRange();
    v.rangeMin = v.dataMin, v.rangeMax = v.dataMax;
    return v;
}

Camera TestCamera(const Volume &v, Projection projection, double azimuth = 30.0) {
    CameraSettings cs;
    cs.angles = {azimuth, 20.0, 5.0};
    cs.projection = projection;
    cs.zoom = 1.3;
    return OrbitCamera(v.WorldBounds(), cs, 41, 33);
}

// Largest absolute difference over every output of the march; infinities must match.
float MaxDifference(const ChannelImage &a, const ChannelImage &b) {
    auto diff = [](const std::vector<float> &x, const std::vector<float> &y) {
        if (x.size() != y.size()) return kInfinity;
        float d = 0.0f;
        for (size_t i = 0; i < x.size(); ++i) {
            if (std::isinf(x[i]) || std::isinf(y[i])) {
                if (x[i] != y[i]) return kInfinity;
                continue;
            }
            d = std::max(d, std::fabs(x[i] - y[i]));
        }
        return d;
    };
    return std::max({diff(a.image.rgba, b.image.rgba), diff(a.image.depth, b.image.depth),
                     diff(a.maxValue, b.maxValue), diff(a.attribute, b.attribute),
                     diff(a.surfaceDepth, b.surfaceDepth)});
}

bool BitIdentical(const ChannelImage &a, const ChannelImage &b) {
    auto same = [](const std::vector<float> &x, const std::vector<float> &y) {
        // memcmp must not see the null data() of an empty vector (UBSan).
        return x.size() == y.size() &&
               (x.empty() || std::memcmp(x.data(), y.data(), x.size() * 4) == 0);
    };
    return same(a.image.rgba, b.image.rgba) && same(a.image.depth, b.image.depth) &&
           same(a.maxValue, b.maxValue) && same(a.attribute, b.attribute) &&
           same(a.surfaceDepth, b.surfaceDepth);
}

struct Scene {
    std::string name;
    TransferFunction tf;
    MarchSettings ms;
};

// The modes and features of the reference, one scene each.
std::vector<Scene> Scenes() {
    std::vector<Scene> s;
    auto add = [&](std::string name, auto edit) {
        Scene sc{name, TransferFunction{}, MarchSettings{}};
        sc.tf.low = 0.12f;  // transparent background: cells to skip
        edit(sc.tf, sc.ms);
        s.push_back(sc);
    };
    add("dvr", [](TransferFunction &, MarchSettings &) {});
    add("dvr-rate1", [](TransferFunction &tf, MarchSettings &) { tf.sampleRate = 1.0f; });
    add("dvr-noskip", [](TransferFunction &tf, MarchSettings &) { tf.low = 0.0f; });
    add("dvr-soft-high", [](TransferFunction &tf, MarchSettings &) {
        tf.softness = 0.05f, tf.high = 0.4f, tf.gamma3d = 1.6f;
    });
    add("dvr-invert",
        [](TransferFunction &tf, MarchSettings &) { tf.invert = true, tf.low = 0.8f; });
    add("dvr-shading-boundary", [](TransferFunction &tf, MarchSettings &ms) {
        tf.shading = true, tf.boundary = 0.05f, tf.lowShading = 0.6f;
        ms.surfaceDepth = true;
    });
    // Shading alone goes through the packets: ambient a' = 0.5 (the a' < 1 branch) with
    // the specular power 10, and a' = 1.4 with power 0 and FluoRender's gradient z step.
    add("dvr-shading", [](TransferFunction &tf, MarchSettings &ms) {
        tf.shading = true, tf.lowShading = 1.5f;
        ms.surfaceDepth = true;
    });
    add("dvr-shading-power0-zstep", [](TransferFunction &tf, MarchSettings &ms) {
        tf.shading = true, tf.lowShading = 0.6f, tf.highShading = 0.0f, tf.gamma3d = 1.3f;
        ms.fluorenderGradient = true;
    });
    // The boundary term after the soft ramp (step 3, then step 4), without shading.
    add("dvr-boundary-soft",
        [](TransferFunction &tf, MarchSettings &) { tf.boundary = 0.08f, tf.softness = 0.06f; });
    // Fog alone (and folded about FluoRender's eye), and fog with shading.
    add("dvr-fog", [](TransferFunction &, MarchSettings &ms) { ms.fog = 0.8f; });
    add("dvr-fog-folded-shading", [](TransferFunction &tf, MarchSettings &ms) {
        ms.fog = 0.5f, ms.fogEye = 40.0f, ms.fogStart = 2.0f, ms.fogEnd = 20.0f;
        tf.shading = true;
    });
    add("dvr-fog-clip-transparent", [](TransferFunction &tf, MarchSettings &ms) {
        ms.fog = 0.7f, tf.transparent = true, tf.offset = 0.6f;
        ms.clip = Box{glm::vec3(0.1f, 0.2f, 0.0f), glm::vec3(0.9f, 0.7f, 0.8f)};
    });
    add("dvr-clip-surface", [](TransferFunction &tf, MarchSettings &ms) {
        tf.gamma3d = 0.7f;
        ms.surfaceDepth = true;
        ms.clip = Box{glm::vec3(0.15f, 0.0f, 0.3f), glm::vec3(0.8f, 0.6f, 1.0f)};
    });
    add("dvr-no-early-stop", [](TransferFunction &tf, MarchSettings &ms) {
        tf.alpha = 1.0f, ms.earlyTermination = 2.0f;
    });
    add("dvr-solid", [](TransferFunction &tf, MarchSettings &) { tf.alphaEnabled = false; });
    add("mip", [](TransferFunction &, MarchSettings &ms) { ms.mode = RenderMode::Mip; });
    add("mip-surface-gamma", [](TransferFunction &tf, MarchSettings &ms) {
        ms.mode = RenderMode::Mip, ms.surfaceDepth = true, tf.gamma3d = 1.5f;
    });
    add("mip-clip", [](TransferFunction &, MarchSettings &ms) {
        ms.mode = RenderMode::Mip;
        ms.clip = Box{glm::vec3(0.2f, 0.1f, 0.0f), glm::vec3(1.0f, 0.9f, 0.55f)};
    });
    add("mip-invert-transparent", [](TransferFunction &tf, MarchSettings &ms) {
        ms.mode = RenderMode::Mip, tf.invert = true, tf.transparent = true;
    });
    // Offset 0.25: every sample with v ≥ 0.25 reaches t = u, so a ray has many equal
    // maxima; the first one must win although the fast marcher looks at a neighbour's
    // maximum first, and the ray may stop once t = u (the bound of the whole volume).
    add("mip-plateau", [](TransferFunction &tf, MarchSettings &ms) {
        ms.mode = RenderMode::Mip, tf.offset = 0.25f;
    });
    add("cmip-z-plateau", [](TransferFunction &tf, MarchSettings &ms) {
        ms.mode = RenderMode::Cmip, ms.colormapSource = ColormapSource::Z, tf.offset = 0.25f;
    });
    for (ColormapSource src : {ColormapSource::Intensity, ColormapSource::X, ColormapSource::Y,
                               ColormapSource::Z, ColormapSource::Gradient})
        add(std::string("cmip-") + ColormapSourceName(src),
            [src](TransferFunction &, MarchSettings &ms) {
                ms.mode = RenderMode::Cmip, ms.colormapSource = src;
                ms.colormapLow = 0.1f, ms.colormapHigh = 0.8f;
            });
    return s;
}

}  // namespace

TEST(FastMarch, SameImageAsReferenceInEveryMode) {
    // Every scene × voxel type × interpolation × projection × kernel. The fast marcher
    // samples the reference's grid with the reference's float operations, so the
    // outputs are bit-identical; a bound of 1e-5 per component is checked too, to report
    // the size of any difference.
    for (VoxelType type : {VoxelType::U8, VoxelType::U16, VoxelType::F32}) {
        Volume vol = TestVolume(type);
        MacrocellGrid grid = BuildMacrocellGrid(vol);
        for (const Scene &sc : Scenes())
            for (Interpolation interp : {Interpolation::Linear, Interpolation::Nearest})
                for (Projection proj : {Projection::Orthographic, Projection::Perspective}) {
                    MarchSettings ms = sc.ms;
                    ms.interpolation = interp;
                    Camera cam = TestCamera(vol, proj);
                    ms.reference = true;
                    ChannelImage ref = RenderChannel(vol, sc.tf, ms, cam);
                    ms.reference = false;
                    // With the grid given and built for the frame.
                    for (bool given : {false, true}) {
                        FastMarchOptions fo;
                        fo.grid = given ? &grid : nullptr;
                        ChannelImage fast = RenderChannelFast(vol, sc.tf, ms, cam, fo);
                        std::string what = sc.name + " " + VoxelTypeName(type) + " " +
                                           InterpolationName(interp) +
                                           (proj == Projection::Perspective ? " persp" : " ortho") +
                                           (given ? " grid given" : "");
                        EXPECT_LE(MaxDifference(ref, fast), 1e-5f) << what;
                        EXPECT_TRUE(BitIdentical(ref, fast)) << what;
                    }
                }
    }
}

TEST(FastMarch, PacketsTakeAxesOfOneVoxel) {
    // A 2D image (one plane), a single row and a single column of planes: the packets read
    // the same voxel where the reference's clamp reads it twice, bit for bit, in DVR
    // (shaded too), MIP and colour-mapped MIP, for every voxel type and interpolation.
    const glm::ivec3 shapes[] = {{23, 17, 1}, {1, 17, 13}, {23, 1, 13}, {1, 1, 19}, {9, 1, 1}};
    for (glm::ivec3 size : shapes)
        for (VoxelType type : {VoxelType::U8, VoxelType::U16, VoxelType::F32}) {
            Volume vol(size, type, glm::dvec3(0.5, 0.6, 1.1));
            for (int z = 0; z < size.z; ++z)
                for (int y = 0; y < size.y; ++y)
                    for (int x = 0; x < size.x; ++x)
                        vol.SetValue(x, y, z, std::floor(HashUniform(3, x + 31 * y, z) * 250.0f));
            vol.ComputeRange();
            VoxelView view;
            view.data = vol.bytes.data(), view.type = type, view.size = size;
            view.bytes = vol.bytes.size();
            ASSERT_TRUE(SimdSampleSupports(view));
            for (const Scene &sc : Scenes()) {
                if (sc.name.find("solid") != std::string::npos) continue;
                for (Interpolation interp : {Interpolation::Linear, Interpolation::Nearest})
                    for (Projection proj : {Projection::Orthographic, Projection::Perspective}) {
                        MarchSettings ms = sc.ms;
                        ms.interpolation = interp;
                        CameraSettings cs;
                        cs.angles = {30.0, 25.0, 0.0};
                        cs.projection = proj;
                        const Camera cam = OrbitCamera(vol.WorldBounds(), cs, 24, 20);
                        FastMarchStats stats;
                        FastMarchOptions fo;
                        fo.stats = &stats;
                        const ChannelImage fast = RenderChannelFast(vol, sc.tf, ms, cam, fo);
                        ms.reference = true;
                        const ChannelImage ref = RenderChannel(vol, sc.tf, ms, cam);
                        const std::string what =
                            sc.name + " " + VoxelTypeName(type) + " " + InterpolationName(interp) +
                            " " + std::to_string(size.x) + "x" + std::to_string(size.y) + "x" +
                            std::to_string(size.z);
                        EXPECT_TRUE(BitIdentical(ref, fast)) << what;
                        EXPECT_GT(stats.runs, 0u) << what;  // the fast marcher ran
                    }
            }
        }
}

TEST(FastMarch, PacketsOnEverySimdTargetSameAsReference) {
    // The packet marcher compiled for each SIMD target (AVX3, AVX2, ..., scalar) against
    // the reference integrator, bit for bit, in every scene on a u16 volume.
    // The targets run include the one the dispatcher picks unforced (Release's).
    const std::string dispatched = SimdTargetName();
    std::string names;
    fluoray::testing::ForEachTarget([&] { names += std::string(" ") + SimdTargetName(); });
    std::printf("SIMD targets run:%s (dispatched unforced: %s)\n", names.c_str(),
                dispatched.c_str());
    EXPECT_NE(names.find(" " + dispatched), std::string::npos) << names;
    Volume vol = TestVolume(VoxelType::U16);
    MacrocellGrid grid = BuildMacrocellGrid(vol);
    for (const Scene &sc : Scenes())
        for (Projection proj : {Projection::Orthographic, Projection::Perspective}) {
            MarchSettings ms = sc.ms;
            Camera cam = TestCamera(vol, proj);
            ms.reference = true;
            ChannelImage ref = RenderChannel(vol, sc.tf, ms, cam);
            ms.reference = false;
            FastMarchOptions fo;
            fo.grid = &grid;
            fluoray::testing::ForEachTarget([&] {
                ChannelImage fast = RenderChannelFast(vol, sc.tf, ms, cam, fo);
                EXPECT_TRUE(BitIdentical(ref, fast))
                    << sc.name << (proj == Projection::Perspective ? " persp" : " ortho");
            });
        }
}

namespace {

// Every packet read through the 64-bit offsets while it lives (ForceWideOffsetsForTest).
struct WideOffsetsForced {
    WideOffsetsForced() { ForceWideOffsetsForTest(true); }
    ~WideOffsetsForced() { ForceWideOffsetsForTest(false); }
};

}  // namespace

TEST(FastMarch, WideOffsetsAreUsedPastThe32BitReach) {
    // No voxels behind these views: only the rule. u8 and u16 are addressed by byte, float
    // by element; 32-bit offsets reach 2^32 of them.
    const uint64_t g4 = uint64_t(1) << 32;
    auto view = [](VoxelType type, glm::ivec3 size, uint64_t bytes) {
        VoxelView v;
        v.type = type, v.size = size, v.bytes = size_t(bytes);
        return v;
    };
    EXPECT_FALSE(UseWideOffsets(view(VoxelType::U16, {1024, 1024, 2048}, g4)));
    EXPECT_TRUE(UseWideOffsets(view(VoxelType::U16, {1024, 1024, 2049}, g4 + 2 * 1024 * 1024)));
    EXPECT_FALSE(UseWideOffsets(view(VoxelType::U8, {1024, 1024, 4096}, g4)));
    EXPECT_TRUE(UseWideOffsets(view(VoxelType::U8, {1024, 1024, 4097}, g4 + 1024 * 1024)));
    EXPECT_FALSE(UseWideOffsets(view(VoxelType::F32, {1024, 1024, 4096}, 4 * g4)));
    EXPECT_TRUE(UseWideOffsets(view(VoxelType::F32, {1024, 1024, 4097}, 4 * g4 + (4 << 20))));
    // Every size is taken, up to 2^32 rows (ny·nz).
    EXPECT_TRUE(SimdSampleSupports(view(VoxelType::U16, {16, 65536, 65536}, 16 * 2 * g4)));
    EXPECT_FALSE(SimdSampleSupports(view(VoxelType::U8, {1, 65536, 65537}, 65536ull * 65537)));
    EXPECT_FALSE(UseWideOffsets(view(VoxelType::U8, {37, 30, 21}, 37 * 30 * 21)));
    {
        WideOffsetsForced forced;
        EXPECT_TRUE(UseWideOffsets(view(VoxelType::U8, {37, 30, 21}, 37 * 30 * 21)));
        EXPECT_FALSE(UseWideOffsets(view(VoxelType::U8, {7, 1, 1}, 7)));  // no 8-byte load
    }
    EXPECT_FALSE(UseWideOffsets(view(VoxelType::U8, {37, 30, 21}, 37 * 30 * 21)));
}

TEST(FastMarch, WideOffsetsGiveTheReferenceImage) {
    // The 64-bit addressing that volumes past 4 GiB take, forced on small volumes: every
    // scene, voxel type and interpolation (a few scenes on every SIMD target), axes of one
    // voxel, and a depth group, bit for bit against the reference. The phantom's last
    // voxels are read (clamped samples at the far faces), so the loads held back from the
    // end are too; the sanitizer build checks that none reads past the data.
    WideOffsetsForced forced;
    for (VoxelType type : {VoxelType::U8, VoxelType::U16, VoxelType::F32}) {
        const Volume vol = TestVolume(type);
        for (const Scene &sc : Scenes())
            for (Interpolation interp : {Interpolation::Linear, Interpolation::Nearest}) {
                MarchSettings ms = sc.ms;
                ms.interpolation = interp;
                const Camera cam = TestCamera(vol, Projection::Perspective);
                ms.reference = true;
                const ChannelImage ref = RenderChannel(vol, sc.tf, ms, cam);
                ms.reference = false;
                const std::string what =
                    sc.name + " " + VoxelTypeName(type) + " " + InterpolationName(interp);
                auto check = [&] {
                    FastMarchStats stats;
                    FastMarchOptions fo;
                    fo.stats = &stats;
                    EXPECT_TRUE(BitIdentical(ref, RenderChannelFast(vol, sc.tf, ms, cam, fo)))
                        << what;
                    if (sc.name.find("solid") == std::string::npos)
                        EXPECT_GT(stats.runs, 0u) << what;  // the packets ran
                };
                const bool everyTarget =
                    sc.name == "dvr-shading" || sc.name == "mip" ||
                    sc.name == "cmip-" + std::string(ColormapSourceName(ColormapSource::Intensity));
                if (everyTarget)
                    fluoray::testing::ForEachTarget(check);
                else
                    check();
            }
    }
    for (glm::ivec3 size : {glm::ivec3{1, 17, 13}, glm::ivec3{23, 1, 13}, glm::ivec3{9, 7, 1}})
        for (VoxelType type : {VoxelType::U8, VoxelType::U16, VoxelType::F32}) {
            Volume vol(size, type, glm::dvec3(0.5, 0.6, 1.1));
            for (int z = 0; z < size.z; ++z)
                for (int y = 0; y < size.y; ++y)
                    for (int x = 0; x < size.x; ++x)
                        vol.SetValue(x, y, z, std::floor(HashUniform(5, x + 29 * y, z) * 250.0f));
            vol.ComputeRange();
            for (RenderMode mode : {RenderMode::Dvr, RenderMode::Mip})
                for (Interpolation interp : {Interpolation::Linear, Interpolation::Nearest}) {
                    TransferFunction tf;
                    tf.low = 0.1f;
                    MarchSettings ms;
                    ms.mode = mode, ms.interpolation = interp;
                    CameraSettings cs;
                    cs.angles = {30.0, 25.0, 0.0};
                    const Camera cam = OrbitCamera(vol.WorldBounds(), cs, 24, 20);
                    const ChannelImage fast = RenderChannelFast(vol, tf, ms, cam);
                    ms.reference = true;
                    EXPECT_TRUE(BitIdentical(RenderChannel(vol, tf, ms, cam), fast))
                        << VoxelTypeName(type) << " " << size.x << "x" << size.y << "x" << size.z;
                }
        }
    PhantomSettings ps;
    ps.size = {30, 26, 20};
    ps.channels = 2;
    const Dataset ds = MakePhantom(ps);
    std::vector<DepthGroupChannel> group(2);
    for (int c = 0; c < 2; ++c) {
        group[size_t(c)].volume = &ds.At(c, 0);
        group[size_t(c)].tf.low = 0.08f;
        group[size_t(c)].tf.shading = c == 0;
    }
    CameraSettings cs;
    cs.angles = {30.0, 20.0, 0.0};
    const Camera cam = OrbitCamera(ds.At(0, 0).WorldBounds(), cs, 32, 28);
    const ChannelImage fast = RenderDepthGroupPacket(CommitDepthGroup(group, cam), {});
    ASSERT_FALSE(fast.image.rgba.empty()) << "the packets declined the group";
    for (DepthGroupChannel &ch : group) ch.settings.reference = true;
    EXPECT_TRUE(BitIdentical(fast, RenderDepthGroup(group, cam)));
}

TEST(FastMarch, RenderChannelDispatchesToTheFastPath) {
    // RenderChannel's default is the fast marcher; its image is the reference's.
    Volume vol = TestVolume(VoxelType::U16);
    TransferFunction tf;
    tf.low = 0.1f;
    MarchSettings ms;
    Camera cam = TestCamera(vol, Projection::Perspective, 150.0);
    ChannelImage a = RenderChannel(vol, tf, ms, cam);
    ChannelImage b = RenderChannelFast(vol, tf, ms, cam);
    ms.reference = true;
    ChannelImage c = RenderChannel(vol, tf, ms, cam);
    EXPECT_TRUE(BitIdentical(a, b));
    EXPECT_TRUE(BitIdentical(a, c));
    EXPECT_GT(a.image.Pixel(20, 16).a, 0.0f);  // the scene is not empty
}

TEST(FastMarch, BitIdenticalForAnyThreadCount) {
    Volume vol = TestVolume(VoxelType::U16, {48, 40, 24});
    TransferFunction tf;
    tf.low = 0.1f;
    Camera cam = TestCamera(vol, Projection::Perspective);
    for (RenderMode mode : {RenderMode::Dvr, RenderMode::Mip, RenderMode::Cmip}) {
        MarchSettings ms;
        ms.mode = mode;
        SetThreadCount(1);
        ChannelImage a = RenderChannelFast(vol, tf, ms, cam);
        SetThreadCount(2);
        ChannelImage b = RenderChannelFast(vol, tf, ms, cam);
        SetThreadCount(0);
        EXPECT_TRUE(BitIdentical(a, b)) << RenderModeName(mode);
    }
}

TEST(FastMarch, SkipsAreExactOnASparseVolume) {
    // One bright voxel in an empty volume, looked at along rays that just graze it and
    // along axis-aligned rays that run exactly on cell faces (x = 8, 16 in index space).
    Volume vol({33, 33, 33}, VoxelType::U8);
    vol.SetValue(16, 16, 16, 255);
    vol.SetValue(8, 24, 8, 200);
    vol.ComputeRange();
    TransferFunction tf;
    tf.low = 0.01f;
    for (RenderMode mode : {RenderMode::Dvr, RenderMode::Mip})
        for (double az : {0.0, 45.0, 90.0, 200.0}) {
            CameraSettings cs;
            cs.angles = {az, az == 45.0 ? 30.0 : 0.0, 0.0};
            Camera cam = OrbitCamera(vol.WorldBounds(), cs, 66, 66);
            MarchSettings ms;
            ms.mode = mode;
            ms.interpolation = Interpolation::Linear;
            ChannelImage fast = RenderChannelFast(vol, tf, ms, cam);
            ms.reference = true;
            ChannelImage ref = RenderChannel(vol, tf, ms, cam);
            EXPECT_TRUE(BitIdentical(ref, fast)) << RenderModeName(mode) << " az " << az;
            float maxA = 0.0f;
            for (size_t i = 3; i < fast.image.rgba.size(); i += 4)
                maxA = std::max(maxA, fast.image.rgba[i]);
            EXPECT_GT(maxA, 0.0f);  // the bright voxels were found, not skipped
        }
}

namespace {

// A MIP-mode frame of `vol` by the fast marcher equals the reference's bit for bit; the
// fast marcher's counts.
FastMarchStats ExpectMipAsReference(const Volume &vol, const TransferFunction &tf, RenderMode mode,
                                    Projection proj, ViewAngles angles, int w, int h,
                                    const std::string &what) {
    MarchSettings ms;
    ms.mode = mode;
    ms.interpolation = Interpolation::Linear;
    CameraSettings cs;
    cs.angles = angles;
    cs.projection = proj;
    const Camera cam = OrbitCamera(vol.WorldBounds(), cs, w, h);
    FastMarchStats stats;
    FastMarchOptions fo;
    fo.stats = &stats;
    const ChannelImage fast = RenderChannelFast(vol, tf, ms, cam, fo);
    ms.reference = true;
    const ChannelImage ref = RenderChannel(vol, tf, ms, cam);
    EXPECT_TRUE(BitIdentical(ref, fast)) << what << " " << RenderModeName(mode)
                                         << (proj == Projection::Perspective ? " persp" : " ortho");
    return stats;
}

}  // namespace

TEST(FastMarch, MipGuessesThatFailAreMarchedAgain) {
    // Packet MIP starts most rays with a guess from their finished neighbours and skips
    // cells below it; a ray whose maximum stays below its guess is marched again. Sparse
    // bright spikes in dim noise make many such rays (a ray that misses every spike next
    // to two that hit one). The image must still be the reference's, bit for bit.
    Volume vol({40, 40, 40}, VoxelType::U16);
    uint32_t state = 12345u;
    auto next = [&] { return state = state * 1664525u + 1013904223u; };
    for (int z = 0; z < 40; ++z)
        for (int y = 0; y < 40; ++y)
            for (int x = 0; x < 40; ++x)
                vol.SetValue(x, y, z, next() % 100 < 3 ? 4000.0f : float(next() % 200));
    vol.ComputeRange();
    for (RenderMode mode : {RenderMode::Mip, RenderMode::Cmip})
        for (Projection proj : {Projection::Orthographic, Projection::Perspective}) {
            const FastMarchStats stats = ExpectMipAsReference(vol, TransferFunction{}, mode, proj,
                                                              {30.0, 20.0, 0.0}, 64, 64, "");
            EXPECT_GT(stats.retries, 0u);  // the failing guesses were exercised
        }
}

TEST(FastMarch, MipWaitsForTheCurveOnlyWhereThatIsExact) {
    // Packet MIP leaves the curve of a clearly brighter sample for later (Packet::defer).
    // Smooth bright blobs in noise make rays climb for many steps (clear new maxima), and
    // an offset of 0.5 saturates their cores (v/m clamped at u: a plateau of equal t,
    // where the first sample must stay the brightest): every curve (γ3 < 1 with u < 1,
    // γ3 > 1 with ε > 0, inverted, α power ≠ 1, which waits for nothing) must give the
    // reference's image bit for bit.
    const glm::ivec3 n{48, 44, 40};
    Volume vol(n, VoxelType::U16);
    uint32_t state = 99u;
    const glm::vec3 centres[3] = {{14, 12, 10}, {33, 30, 25}, {20, 34, 30}};
    for (int z = 0; z < n.z; ++z)
        for (int y = 0; y < n.y; ++y)
            for (int x = 0; x < n.x; ++x) {
                float value = 0.0f;
                for (glm::vec3 c : centres) {
                    const glm::vec3 d = glm::vec3(x, y, z) - c;
                    value += 4000.0f * std::exp(-glm::dot(d, d) / 40.0f);
                }
                state = state * 1664525u + 1013904223u;
                vol.SetValue(x, y, z, std::min(value + float(state >> 24), 4095.0f));
            }
    vol.ComputeRange();
    struct Curve {
        float gamma3d, offset;
        bool invert, transparent;
    };
    for (Curve k : {Curve{0.5f, 0.5f, false, false}, Curve{2.0f, 0.5f, false, false},
                    Curve{0.7f, 1.0f, true, false}, Curve{0.5f, 0.5f, false, true}})
        for (RenderMode mode : {RenderMode::Mip, RenderMode::Cmip})
            for (Projection proj : {Projection::Orthographic, Projection::Perspective}) {
                TransferFunction tf;
                tf.gamma3d = k.gamma3d, tf.offset = k.offset, tf.invert = k.invert;
                tf.transparent = k.transparent;
                ExpectMipAsReference(
                    vol, tf, mode, proj, {35.0, 25.0, 0.0}, 72, 64,
                    "γ3 " + std::to_string(k.gamma3d) + " m " + std::to_string(k.offset) + " inv " +
                        std::to_string(k.invert) + " p2 " + std::to_string(k.transparent));
            }
}

TEST(FastMarch, DepthGroupPacketsTakeShadingBoundaryAndFog) {
    // A depth group whose channels shade (ambient a' < 1 and > 1), extract a boundary and
    // ask for fog runs on the packets (RenderDepthGroupPacket returns an image) and equals
    // the group reference (IntegrateRayDepthGroup, which has no fog) bit for bit.
    PhantomSettings ps;
    ps.size = {40, 36, 28};
    ps.channels = 3;
    ps.spacing = {0.6, 0.6, 1.5};
    const Dataset ds = MakePhantom(ps);
    std::vector<DepthGroupChannel> group;
    for (int c = 0; c < 3; ++c) {
        DepthGroupChannel ch;
        ch.volume = &ds.At(c, 0);
        ch.tf.low = 0.08f + 0.02f * float(c);
        ch.tf.color = glm::vec3(c == 0, c == 1, c == 2);
        ch.tf.shading = c != 1;
        ch.tf.lowShading = c == 0 ? 1.5f : 0.4f;
        ch.tf.boundary = c == 1 ? 0.06f : 0.0f;
        ch.settings.fog = 0.6f;
        group.push_back(ch);
    }
    for (Projection proj : {Projection::Orthographic, Projection::Perspective}) {
        CameraSettings cs;
        cs.projection = proj;
        cs.angles = {30.0, 20.0, 0.0};
        const Camera cam = OrbitCamera(ds.At(0, 0).WorldBounds(), cs, 44, 40);
        const ChannelImage fast = RenderDepthGroupPacket(CommitDepthGroup(group, cam), {});
        ASSERT_FALSE(fast.image.rgba.empty()) << "the packets declined the group";
        std::vector<DepthGroupChannel> ref = group;
        for (DepthGroupChannel &ch : ref) ch.settings.reference = true;
        const ChannelImage slow = RenderDepthGroup(ref, cam);
        EXPECT_TRUE(BitIdentical(fast, slow)) << int(proj);
        EXPECT_GT(fast.image.Pixel(22, 20).a, 0.0f);  // not an empty picture
    }
}

TEST(MacrocellGrid, RangesIncludeTheHighApron) {
    // 2B + 1 voxels per axis → base voxels 0…2B − 1 → cells [0, B) and [B, 2B), two per
    // axis. Cell 0 covers voxels 0…B (its apron is voxel B), cell 1 covers B…2B.
    const int B = kMacrocellSize;
    Volume vol({2 * B + 1, 2 * B + 1, 2 * B + 1}, VoxelType::U16);
    vol.SetValue(B, 3, 3, 1000);
    vol.SetValue(2 * B, 2 * B, 2 * B, 7);
    vol.ComputeRange();
    MacrocellGrid g = BuildMacrocellGrid(vol);
    ASSERT_EQ(g.cells, glm::ivec3(2));
    EXPECT_EQ(g.range[g.Index(0, 0, 0)], glm::vec2(0.0f, 1000.0f));  // via the apron
    EXPECT_EQ(g.range[g.Index(1, 0, 0)], glm::vec2(0.0f, 1000.0f));
    EXPECT_EQ(g.range[g.Index(0, 1, 0)], glm::vec2(0.0f, 0.0f));
    EXPECT_EQ(g.range[g.Index(1, 1, 1)], glm::vec2(0.0f, 7.0f));
    EXPECT_EQ(MacrocellCount(1), 1);
    EXPECT_EQ(MacrocellCount(B + 1), 1);  // base voxels 0…B − 1
    EXPECT_EQ(MacrocellCount(B + 2), 2);  // base voxel B starts the second cell
}

TEST(MacrocellGrid, ClassificationFollowsTheThresholds) {
    // u8: x = raw/255, s = 1, so v = raw/255. Threshold lo = 0.5 with width w = 0.1
    // rejects v < 0.4: a cell of raw [0, 100] (v ≤ 0.392) is empty, [0, 103] is not
    // (v = 0.404). hi = 0.2 (w = 0.1) rejects v > 0.3 too: [200, 250] is empty.
    Volume vol({3, 3, 3}, VoxelType::U8);
    vol.ComputeRange();
    MacrocellGrid g = BuildMacrocellGrid(vol);
    TransferFunction tf;
    tf.low = 0.5f, tf.softness = 0.1f;
    auto classify = [&](glm::vec2 range, const TransferFunction &f) {
        g.range[0] = range;
        return ClassifyMacrocells(g, CommitTransferFunction(f, vol, 1.0f))[0];
    };
    EXPECT_EQ(classify({0, 100}, tf), -kInfinity);
    EXPECT_NEAR(classify({0, 103}, tf), 103.0f / 255.0f, 1e-5);
    TransferFunction band = tf;
    band.low = 0.0f, band.high = 0.2f;
    EXPECT_EQ(classify({200, 250}, band), -kInfinity);
    EXPECT_GT(classify({20, 250}, band), 0.9f);
    // Inverted: v = 1 − x; raw [200, 255] gives v ≤ 0.216 < 0.4: empty.
    TransferFunction inv = tf;
    inv.invert = true;
    EXPECT_EQ(classify({200, 255}, inv), -kInfinity);
    EXPECT_NEAR(classify({100, 255}, inv), 1.0f - 100.0f / 255.0f, 1e-5);
}

TEST(MacrocellGrid, EmptyDistanceIsChebyshevToTheNearestLiveCell) {
    // 12 × 5 × 3 cells, one live cell at (3, 2, 1): the distance of cell c is
    // max(|cx − 3|, |cy − 2|, |cz − 1|), capped at kMaxEmptyDistance.
    MacrocellGrid g;
    g.cells = {12, 5, 3};
    std::vector<float> vMax(12 * 5 * 3, -kInfinity);
    vMax[g.Index(3, 2, 1)] = 0.5f;
    std::vector<uint8_t> d = EmptyDistance(g, vMax);
    EXPECT_EQ(d[g.Index(3, 2, 1)], 0);
    EXPECT_EQ(d[g.Index(4, 2, 1)], 1);
    EXPECT_EQ(d[g.Index(2, 0, 0)], 2);                   // max(1, 2, 1)
    EXPECT_EQ(d[g.Index(9, 4, 2)], 6);                   // max(6, 2, 1)
    EXPECT_EQ(d[g.Index(0, 4, 0)], 3);                   // max(3, 2, 1)
    EXPECT_EQ(d[g.Index(11, 0, 0)], kMaxEmptyDistance);  // 8 = the cap
    // A second live cell nearer to the far end.
    vMax[g.Index(11, 4, 2)] = 0.1f;
    d = EmptyDistance(g, vMax);
    EXPECT_EQ(d[g.Index(9, 4, 2)], 2);
    EXPECT_EQ(d[g.Index(7, 2, 1)], 4);  // max(4, 0, 0) from (3, 2, 1); max(4, 2, 1) from the other
    // No live cell at all: every cell at the cap.
    std::vector<float> none(12 * 5 * 3, -kInfinity);
    for (uint8_t v : EmptyDistance(g, none)) ASSERT_EQ(v, kMaxEmptyDistance);
}

TEST(MacrocellGrid, SubcellsAreLiveWhereAVoxelReaches) {
    // 20 × 12 × 10 voxels: 3 × 2 × 2 cells of 8³, 5 × 3 × 3 sub-cells of 4³. Sub-cell s
    // covers voxels [4s, 4s + 4] (its own and the apron), so one bright voxel at
    // (8, 4, 5) makes sub-cells x ∈ {1, 2}, y ∈ {0, 1}, z = 1 live and no other.
    Volume vol({20, 12, 10}, VoxelType::U16);
    vol.SetValue(8, 4, 5, 3000.0f);
    vol.ComputeRange();
    const MacrocellGrid g = BuildMacrocellGrid(vol);
    ASSERT_EQ(g.cells, glm::ivec3(3, 2, 2));
    ASSERT_EQ(g.subcells, glm::ivec3(5, 3, 3));
    EXPECT_EQ(g.subRange[g.SubIndex(2, 1, 1)].hi, 3000);
    EXPECT_EQ(g.subRange[g.SubIndex(3, 1, 1)].hi, 0);
    EXPECT_EQ(g.range[g.Index(0, 0, 0)].y, 3000.0f);  // a cell is its sub-cells' union
    EXPECT_EQ(g.range[g.Index(1, 0, 0)].y, 3000.0f);
    EXPECT_EQ(g.range[g.Index(2, 0, 0)].y, 0.0f);
    TransferFunction t;
    t.low = 0.1f;
    const TransferFunctionConstants tf = CommitTransferFunction(t, vol, 1.0f);
    const std::vector<float> v = ClassifySubcells(g, tf);
    for (int z = 0; z < 3; ++z)
        for (int y = 0; y < 3; ++y)
            for (int x = 0; x < 5; ++x) {
                const bool live = (x == 1 || x == 2) && (y == 0 || y == 1) && z == 1;
                EXPECT_EQ(v[g.SubIndex(x, y, z)] > -kInfinity, live) << x << y << z;
            }
    // Distances in sub-cells: (0, 0, 1) is next to (1, 0, 1); (4, 2, 0) is
    // max(2, 1, 1) = 2 from (2, 1, 1).
    const std::vector<uint8_t> d = SubcellEmptyDistance(g.subcells, v);
    EXPECT_EQ(d[g.SubIndex(1, 1, 1)], 0);
    EXPECT_EQ(d[g.SubIndex(0, 0, 1)], 1);
    EXPECT_EQ(d[g.SubIndex(4, 2, 0)], 2);
    // A grid without sub-cell ranges (f32 volumes, or built for MIP) gives each sub-cell
    // its cell's bound: cells (0, 0, 0) and (1, 0, 0) are live, i.e. the sub-cells with
    // x ≤ 3, y ≤ 1, z ≤ 1.
    Volume f({20, 12, 10}, VoxelType::F32);
    f.SetValue(8, 4, 5, 3000.0f);
    f.ComputeRange();
    auto cellBounds = [&](const Volume &volume, bool subcells) {
        const MacrocellGrid gc = BuildMacrocellGrid(volume, subcells);
        EXPECT_TRUE(gc.subRange.empty());
        const std::vector<float> vc = ClassifySubcells(gc, CommitTransferFunction(t, volume, 1.0f));
        for (int z = 0; z < 3; ++z)
            for (int y = 0; y < 3; ++y)
                for (int x = 0; x < 5; ++x)
                    EXPECT_EQ(vc[gc.SubIndex(x, y, z)] > -kInfinity, x <= 3 && y <= 1 && z <= 1)
                        << x << y << z;
    };
    cellBounds(f, true);
    cellBounds(vol, false);
}

TEST(MacrocellGrid, RangesAreTheMinAndMaxOfTheirVoxels) {
    // Random voxels, sizes that cut the last block short on every axis: every sub-cell's
    // range is the min and max over its voxels [4s, min(4s + 4, n − 1)] per axis, and every
    // cell's over [8c, min(8c + 8, n − 1)], counted directly.
    for (VoxelType type : {VoxelType::U8, VoxelType::U16}) {
        const glm::ivec3 n{23, 18, 10};
        Volume vol(n, type);
        uint32_t state = 7u;
        for (int z = 0; z < n.z; ++z)
            for (int y = 0; y < n.y; ++y)
                for (int x = 0; x < n.x; ++x) {
                    state = state * 1664525u + 1013904223u;
                    vol.SetValue(x, y, z,
                                 float((state >> 8) % (type == VoxelType::U8 ? 256 : 65536)));
                }
        const MacrocellGrid g = BuildMacrocellGrid(vol);
        ASSERT_EQ(g.subcells, glm::ivec3(6, 5, 3));
        auto brute = [&](int B, glm::ivec3 c) {
            float lo = kInfinity, hi = -kInfinity;
            for (int z = c.z * B; z <= std::min(c.z * B + B, n.z - 1); ++z)
                for (int y = c.y * B; y <= std::min(c.y * B + B, n.y - 1); ++y)
                    for (int x = c.x * B; x <= std::min(c.x * B + B, n.x - 1); ++x)
                        lo = std::min(lo, vol.Value(x, y, z)),
                        hi = std::max(hi, vol.Value(x, y, z));
            return glm::vec2(lo, hi);
        };
        for (int z = 0; z < g.subcells.z; ++z)
            for (int y = 0; y < g.subcells.y; ++y)
                for (int x = 0; x < g.subcells.x; ++x) {
                    const SubcellRange r = g.subRange[g.SubIndex(x, y, z)];
                    ASSERT_EQ(glm::vec2(r.lo, r.hi), brute(4, {x, y, z})) << x << y << z;
                }
        for (const MacrocellGrid &gc : {g, BuildMacrocellGrid(vol, false)})
            for (int z = 0; z < gc.cells.z; ++z)
                for (int y = 0; y < gc.cells.y; ++y)
                    for (int x = 0; x < gc.cells.x; ++x)
                        ASSERT_EQ(gc.range[gc.Index(x, y, z)], brute(8, {x, y, z})) << x << y << z;
    }
}

TEST(FastMarch, DvrJumpsTheDeadSubcellsOfALiveCell) {
    // A 2³ block of bright voxels at (1..2)³ makes cell (0, 0, 0) live but only its
    // sub-cell (0, 0, 0) (voxels 0–4 per axis). Front view, 2 pixels per voxel, 2 samples
    // per voxel: the rays whose base voxels have x, y < 4 (9 × 9 of them) sample about
    // 9 times in that sub-cell; the other 17² − 81 rays through the live cell jump their
    // dead sub-cells and take none. Without the sub-cells, each of the 289 rays would
    // take about 17 samples in the cell (~4900). The image is the reference's.
    Volume vol({32, 32, 32}, VoxelType::U16);
    for (int z = 1; z <= 2; ++z)
        for (int y = 1; y <= 2; ++y)
            for (int x = 1; x <= 2; ++x) vol.SetValue(x, y, z, 3000.0f);
    vol.ComputeRange();
    TransferFunction tf;
    tf.low = 0.1f;
    MarchSettings ms;
    ms.interpolation = Interpolation::Linear;
    Camera cam = OrbitCamera(vol.WorldBounds(), CameraSettings{}, 64, 64);
    FastMarchStats stats;
    FastMarchOptions fo;
    fo.stats = &stats;
    ChannelImage fast = RenderChannelFast(vol, tf, ms, cam, fo);
    ms.reference = true;
    ChannelImage ref = RenderChannel(vol, tf, ms, cam);
    EXPECT_TRUE(BitIdentical(ref, fast));
    EXPECT_GT(stats.samplesTaken, 81u * 8u);
    EXPECT_LT(stats.samplesTaken, 81u * 11u);
}

TEST(MacrocellGrid, MipBoundCoversTheCurve) {
    // t = clamp(v/m, ε, u)^e. γ3 = 0.5 → e = 2, ε = 0, u = 0.9999; m = 0.5.
    TransferFunctionConstants tf;
    tf.e = 2.0f, tf.tMin = 0.0f, tf.tMax = 0.9999f, tf.offset = 0.5f;
    std::vector<float> b = MipCellBound({-kInfinity, 0.25f, 0.0f, 3.0f}, tf);
    EXPECT_EQ(b[0], -kInfinity);              // every sample rejected
    EXPECT_GE(b[1], 0.25f);                   // (0.25/0.5)² = 0.25
    EXPECT_LE(b[1], 0.25f * (1.0f + 2e-4f));  // only the pow margin above
    EXPECT_GE(b[2], 0.0f);
    EXPECT_LT(b[2], 1e-20f);
    // The plateau: capped at the curve's maximum, which is u^e to float precision and
    // at least every t of the floats just below u (x^e in float is monotone only up to
    // rounding, core/pow.h).
    const double plateau = std::pow(0.9999, 2.0);
    EXPECT_NEAR(b[3], plateau, 4e-7 * plateau);
    for (float x = 0.9999f; x > 0.9998f; x = std::nextafter(x, 0.0f))
        ASSERT_GE(b[3], PowF(x, 2.0f));
    // A soft ramp or a boundary makes v no bound on t: no skipping.
    tf.w = 0.05f;
    for (float v : MipCellBound({0.25f, -kInfinity}, tf)) EXPECT_EQ(v, kInfinity);
}

TEST(PowF, WithinItsErrorBoundOfTheExactPower) {
    // core/pow.h: relative error ≤ (|y| + 4)·2^-23·ln 2, y = e·log2 x; exact at x = 1 and
    // x = 0, and e = 1 returns x itself.
    double worst = 0.0;
    for (float e : {0.25f, 0.5f, 1.0f / 0.7f, 2.0f, 3.3f, 10.0f})
        for (int i = 0; i <= 20000; ++i) {
            float x = std::pow(10.0f, -6.0f + 6.0f * float(i) / 20000.0f);  // 1e-6 … 1
            double exact = std::pow(double(x), double(e));
            if (exact < 1e-37) continue;  // past float's normal range
            double y = double(e) * std::log2(double(x));
            double bound = (std::fabs(y) + 4.0) * std::ldexp(1.0, -23) * 0.6931471805599453;
            double err = std::fabs(PowF(x, e) - exact) / exact;
            worst = std::max(worst, err / bound);
            ASSERT_LE(err, bound) << "x " << x << " e " << e;
        }
    EXPECT_GT(worst, 0.0);  // the loop looked at inexact cases
    EXPECT_EQ(PowF(1.0f, 2.7f), 1.0f);
    EXPECT_EQ(PowF(0.0f, 2.7f), 0.0f);
    EXPECT_EQ(PowF(0.3f, 1.0f), 0.3f);
    EXPECT_TRUE(std::isnan(PowF(-0.5f, 2.7f)));
}

TEST(PowF, ExpWithinItsErrorBound) {
    // ExpF(x) = Exp2Clamped(x·log2 e): the product rounds (|y|·2^-24 relative in y, so
    // |y|·2^-24·ln 2 in the result) and the exp2 step adds a few ulps; over the fog's
    // range [−6.25, 0] and beyond, the relative error stays within (|y| + 4)·2^-23·ln 2.
    for (int i = 0; i <= 20000; ++i) {
        const float x = -20.0f + 25.0f * float(i) / 20000.0f;  // −20 … 5
        const double exact = std::exp(double(x));
        const double y = double(x) * 1.4426950408889634;
        const double bound = (std::fabs(y) + 4.0) * std::ldexp(1.0, -23) * 0.6931471805599453;
        ASSERT_LE(std::fabs(ExpF(x) - exact) / exact, bound) << "x " << x;
    }
    EXPECT_EQ(ExpF(0.0f), 1.0f);
}

TEST(PowF, MonotoneBeyondItsMargin) {
    // v ≤ w·(1 − margin) ⇒ PowF(v) ≤ PowF(w), checked on dense neighbourhoods.
    for (float e : {0.25f, 1.0f / 0.7f, 4.0f})
        for (float w : {1e-4f, 0.013f, 0.37f, 0.9999f}) {
            float pw = PowF(w, e);
            float v = w * (1.0f - kPowMonotoneMargin);
            for (int i = 0; i < 2000; ++i, v = std::nextafter(v, 0.0f))
                ASSERT_LE(PowF(v, e), pw) << v << " " << w << " " << e;
        }
}

TEST(PowF, SimdCopyIsBitIdentical) {
    // The packet marcher's vector PowF equals the scalar one lane for lane, including
    // denormals, zero, one, infinity and NaN.
    std::vector<float> x;
    for (int i = 0; i < 5000; ++i) x.push_back(HashUniform(5, i, 0) * 1.2f);
    for (int i = 0; i < 200; ++i) x.push_back(std::ldexp(HashUniform(5, i, 1), -130));
    for (float s : {0.0f, 1.0f, 1e-38f, 3e-39f, kInfinity, -0.5f, std::nanf("")}) x.push_back(s);
    std::vector<float> out(x.size());
    fluoray::testing::ForEachTarget([&] {
        for (float e : {0.25f, 1.0f, 1.0f / 0.7f, 2.0f, 7.5f}) {
            PowSimdForTest(x.data(), e, out.data(), x.size());
            for (size_t i = 0; i < x.size(); ++i) {
                float ref = PowF(x[i], e);
                ASSERT_TRUE(std::memcmp(&ref, &out[i], 4) == 0) << x[i] << "^" << e;
            }
        }
    });
}
