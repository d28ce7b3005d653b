// Fidelity to FluoRender 2.26: every case of the shared reference folder rendered from its
// .vrp at the reference image's canvas size, compared on the lit region (render/compare.h).
// The floors are the figures measured when this was written (docs/fluorender-fidelity.md),
// loosened by a little for floating-point drift: they catch regressions, they are not the
// targets (SSIM ≥ 0.98, NRMSE ≤ 0.10), which some cases do not reach yet. Skipped when the
// reference folder or the shared data are absent, and in sanitizer or unoptimised builds
// (the 934 × 870 canvases take about 45 s in all in a Release build on 2 cores).
#include <filesystem>
#include <map>
#include <tuple>

#include <gtest/gtest.h>

#include "core/error.h"
#include "io/format.h"
#include "io/image_io.h"
#include "io/vrp.h"
#include "render/compare.h"
#include "render/scene_renderer.h"
#include "shared_data.h"

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define FLUORAY_FIDELITY_SANITIZED 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define FLUORAY_FIDELITY_SANITIZED 1
#endif

using namespace fluoray;

namespace {

const std::string kRefDir = std::string(FLUORAY_REFERENCE_DIR) + "/fluorender-2.26";

// Whole files through io/ReadDataset, with a project's voxel size applied.
class FileVolumes : public VolumeProvider {
  public:
    const Volume &Get(const VolumeRef &ref, int frame) override {
        auto it = files_.find(ref.file);
        if (it == files_.end()) it = files_.emplace(ref.file, ReadDataset(ref.file)).first;
        const Dataset &ds = it->second;
        int t = ref.frame >= 0 ? ref.frame : frame;
        const Volume &v = ds.At(ref.channel, t);
        if (!(ref.spacing.x > 0.0)) return v;
        auto key = std::make_tuple(ref.file, ref.channel, t);
        auto r = respaced_.find(key);
        if (r == respaced_.end()) {
            Volume copy = v;
            copy.spacing = ref.spacing;
            r = respaced_.emplace(key, std::move(copy)).first;
        }
        return r->second;
    }

  private:
    std::map<std::string, Dataset> files_;
    std::map<std::tuple<std::string, int, int>, Volume> respaced_;
};

struct Floor {
    const char *name;
    double ssim;   // lit-region luma SSIM at least this
    double nrmse;  // lit-region NRMSE at most this
};

// Measured (Release, docs/fluorender-fidelity.md) minus 0.002 SSIM, plus 0.005 NRMSE.
const Floor kFloors[] = {
    {"dvr_default", 0.997, 0.019},    {"dvr_default_z4", 0.997, 0.019},
    {"dvr_tf_a_z4", 0.996, 0.026},    {"mip_default_z4", 0.997, 0.027},
    {"dvr_shading_z4", 0.997, 0.028}, {"tone_equalize_vol_z4", 0.995, 0.086},
    {"dna_composite", 0.996, 0.030},  {"shadow_noswap", 0.997, 0.040},
    {"dvr_rot_y_045", 0.997, 0.019},  {"time_t10", 0.992, 0.046},
    {"clip_z", 0.997, 0.020},         {"fog", 0.997, 0.037},
};

class Fidelity : public testing::TestWithParam<Floor> {};

}  // namespace

TEST_P(Fidelity, LitRegionMatchesFluoRender) {
#if defined(FLUORAY_FIDELITY_SANITIZED) || !defined(NDEBUG)
    GTEST_SKIP() << "fidelity renders run only in optimised builds without sanitizers";
#endif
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
    scene.width = reference.width;
    scene.height = reference.height;
    FileVolumes volumes;
    Image render = RenderScene(scene, volumes);
    Comparison c = CompareImages(render, reference);
    ASSERT_FALSE(c.litRegion.All());
    EXPECT_GE(c.lit.ssim, f.ssim) << f.name;
    EXPECT_LE(c.lit.nrmse, f.nrmse) << f.name;
}

INSTANTIATE_TEST_SUITE_P(FluoRender226, Fidelity, testing::ValuesIn(kFloors),
                         [](const testing::TestParamInfo<Floor> &i) {
                             return std::string(i.param.name);
                         });
