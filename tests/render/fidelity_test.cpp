// Fidelity to FluoRender 2.26: every case of the shared reference folder rendered from its
// .vrp at the reference image's canvas size, compared on the lit region (render/compare.h).
// The floors are the figures measured when this was written (docs/fluorender-fidelity.md),
// loosened by a little for floating-point drift: they catch regressions, they are not the
// targets (SSIM ≥ 0.98, NRMSE ≤ 0.10), which some cases do not reach yet. Skipped when the
// reference folder or the shared data are absent (failing instead with CI=true).
// In sanitizer and unoptimised builds the canvases are halved (the 934 × 870 canvases take
// about 45 s in all in a Release build on 2 cores): each case renders at half the
// reference's width and height and is compared with the reference averaged over 2 × 2
// pixels, against floors measured that way. FLUORAY_FIDELITY_HALF=1 does the same in any
// build (how those floors were measured).
#include <filesystem>

#include <gtest/gtest.h>

#include "core/error.h"
#include "io/image_io.h"
#include "io/vrp.h"
#include "render/compare.h"
#include "render/fidelity_util.h"
#include "render/scene_renderer.h"
#include "shared_data.h"

using namespace fluoray;
using fluoray_tests::FileVolumes;
using fluoray_tests::HalfSize;
using fluoray_tests::HalveImage;

namespace {

const std::string kRefDir = std::string(FLUORAY_REFERENCE_DIR) + "/fluorender-2.26";

struct Floor {
    const char *name;
    double ssim;   // lit-region luma SSIM at least this
    double nrmse;  // lit-region NRMSE at most this
    // The same at half the width and height against the 2 × 2 averaged reference.
    double halfSsim, halfNrmse;
};

// Measured (Release, docs/fluorender-fidelity.md) minus 0.002 SSIM, plus 0.005 NRMSE; the
// half-size pair measured the same way (FLUORAY_FIDELITY_HALF=1, Release). Half-size
// figures are lower, most for fog and shadow_noswap.
const Floor kFloors[] = {
    {"dvr_default", 0.998, 0.007, 0.995, 0.065},
    {"dvr_default_z4", 0.998, 0.007, 0.997, 0.022},
    {"dvr_tf_a_z4", 0.998, 0.006, 0.997, 0.017},
    {"mip_default_z4", 0.998, 0.006, 0.997, 0.030},
    {"dvr_shading_z4", 0.998, 0.007, 0.997, 0.047},
    {"tone_equalize_vol_z4", 0.995, 0.086, 0.978, 0.166},
    {"dna_composite", 0.998, 0.007, 0.995, 0.035},
    {"shadow_noswap", 0.997, 0.039, 0.992, 0.226},
    {"dvr_rot_y_045", 0.998, 0.006, 0.997, 0.040},
    {"time_t10", 0.997, 0.009, 0.997, 0.009},
    {"clip_z", 0.998, 0.006, 0.994, 0.066},
    {"fog", 0.998, 0.006, 0.942, 0.377},
};

class Fidelity : public testing::TestWithParam<Floor> {};

}  // namespace

TEST_P(Fidelity, LitRegionMatchesFluoRender) {
    const Floor &f = GetParam();
    std::string vrp = kRefDir + "/" + f.name + ".vrp", png = kRefDir + "/" + f.name + ".png";
    if (!std::filesystem::exists(vrp) || !std::filesystem::exists(png))
        FLUORAY_SKIP_WITHOUT_SHARED("reference case " << f.name << " absent");
    std::vector<std::string> warnings;
    Scene scene;
    try {
        scene = ReadProject(vrp, &warnings);
    } catch (const Error &e) {
        FLUORAY_SKIP_WITHOUT_SHARED("shared data absent: " << e.what());
    }
    EXPECT_TRUE(warnings.empty()) << warnings[0];
    Image reference = ReadImage(png);
    const bool half = HalfSize();
    if (half) reference = HalveImage(reference);
    scene.width = reference.width;
    scene.height = reference.height;
    FileVolumes volumes;
    Image render = RenderScene(scene, volumes);
    Comparison c = CompareImages(render, reference);
    ASSERT_FALSE(c.litRegion.All());
    std::printf("%s %dx%d: lit SSIM %.4f, NRMSE %.4f\n", f.name, scene.width, scene.height,
                c.lit.ssim, c.lit.nrmse);
    EXPECT_GE(c.lit.ssim, half ? f.halfSsim : f.ssim) << f.name << (half ? " (half size)" : "");
    EXPECT_LE(c.lit.nrmse, half ? f.halfNrmse : f.nrmse) << f.name << (half ? " (half size)" : "");
}

INSTANTIATE_TEST_SUITE_P(FluoRender226, Fidelity, testing::ValuesIn(kFloors),
                         [](const testing::TestParamInfo<Floor> &i) {
                             return std::string(i.param.name);
                         });
