// Every file of the shared data (../shared/data, MANIFEST.tsv) through ReadDataset: size,
// channels, time points, storage type and spacing as the manifest states them, and a
// voxel checksum equal to that of an independent reader.
//
// Where the expected values come from:
// - size, channels, frames, type: MANIFEST.tsv's shape_axes and dtype columns (and equal
//   to the independent readers' array shapes).
// - spacing: the microns per voxel in MANIFEST.tsv's description column, which rounds to
//   3-4 digits (hence the relative tolerance); -1 where the manifest states none.
// - sum and weighted: printed by tests/io/expected_checksums.py (tifffile 2023.2.3 and
//   Pillow 9.4 for TIFF/OME-TIFF/series, olefile 0.46 + tifffile for OIB, numpy parsers
//   written from the layout descriptions for ND2 and CZI), run once as
//   `/usr/bin/python3 tests/io/expected_checksums.py /work/shared/data` and pasted below.
//   Checksum: voxels v_i in (t, c, z, y, x) order, x fastest; sum = Σ v_i and
//   weighted = Σ (i + 1)·v_i, both mod 2^64.
// Sources and licences of the files: MANIFEST.tsv (NEUBIAS training-resources CC-BY-4.0,
// stardist BSD-3, napari-stress BSD-3, bigdataprocessor2 BSD-style, pycudadecon MIT,
// BioImageAnalysisNotebooks CC-BY-4.0/BSD-3, scifio BSD-2, oiffile BSD-3, pims_nd2
// BSD-3-style, aicsimageio BSD-3).
#include <cmath>

#include <gtest/gtest.h>

#include "io/format.h"
#include "io/io_test_util.h"
#include "shared_data.h"

namespace fluoray {
namespace {

struct Expected {
    const char *file;
    int x, y, z, c, t;
    VoxelType type;
    uint64_t sum, weighted;
};

// Output of tests/io/expected_checksums.py (see above), pasted unchanged.
const Expected kExpected[] = {
    {"aicsimageio_s_1_t_1_c_1_z_1.ome.tiff", 475, 325, 1, 1, 1, VoxelType::U16, 563709458u,
     43038001774486u},
    {"bdp2_microglia_series/volume--C00--T84.tif", 191, 110, 58, 1, 3, VoxelType::U16, 18231398u,
     33132392910012u},
    {"bian_Bead_Image1_crop.tif", 150, 150, 41, 1, 1, VoxelType::U8, 1443760u, 742876828450u},
    {"napari-stress_ExampleTifSequence.tif", 31, 30, 16, 1, 21, VoxelType::U8, 4502535u,
     692338964461u},
    {"neubias_xyz_8bit__chromosomes.tif", 126, 152, 40, 1, 1, VoxelType::U16, 93054994u,
     35710125320525u},
    {"neubias_xyz_8bit__mitotic_plate_calibrated.tif", 263, 263, 6, 1, 1, VoxelType::U8, 4380918u,
     931673679608u},
    {"neubias_xyz_8bit__nuclei_autothresh.tif", 132, 118, 37, 1, 1, VoxelType::U8, 6618862u,
     2239342962375u},
    {"neubias_xyz__multiple_images.czi", 251, 251, 2, 1, 1, VoxelType::U16, 1704845714u,
     106311282417159u},
    {"neubias_xyz_calibrated_16bit__golgi_bfa.tif", 147, 137, 25, 1, 1, VoxelType::U16, 28822807u,
     8804421043555u},
    {"neubias_xyzc_16bit__dna_conf_wf.tif", 133, 130, 45, 2, 1, VoxelType::U16, 1099615514u,
     1006592980690547u},
    {"neubias_xyzc_16bit__spots.tif", 89, 88, 17, 2, 1, VoxelType::U16, 314958881u,
     42848108505975u},
    {"oiffile_test.oib", 256, 256, 1, 3, 1, VoxelType::U16, 22899363u, 3556051648225u},
    {"pims_nd2_cluster.nd2", 38, 31, 10, 2, 3, VoxelType::U16, 4832891u, 148160703910u},
    {"pycudadecon_psf.tif", 128, 128, 61, 1, 1, VoxelType::U16, 143016022u, 71052819052866u},
    {"scifio_leica_stack/leica_stack_Series014_z000_ch00.tif", 256, 256, 3, 1, 1, VoxelType::U8,
     9108627u, 939624278496u},
    {"stardist_img3d.tif", 57, 61, 31, 1, 1, VoxelType::U16, 21342435u, 1157017050311u},
};

// Microns per voxel from MANIFEST.tsv's descriptions (x = y there); -1 = not stated.
struct ExpectedSpacing {
    const char *file;
    double xy, z;
};
const ExpectedSpacing kSpacing[] = {
    {"aicsimageio_s_1_t_1_c_1_z_1.ome.tiff", 1.0833, -1},
    {"bian_Bead_Image1_crop.tif", 0.0225, 0.125},
    {"neubias_xyz_8bit__chromosomes.tif", 0.0339, 0.15},
    {"neubias_xyz_8bit__mitotic_plate_calibrated.tif", 0.0852, 3.0},
    {"neubias_xyz_8bit__nuclei_autothresh.tif", 0.829, 4.0},
    {"neubias_xyz__multiple_images.czi", 0.1956, 0.3},
    {"neubias_xyz_calibrated_16bit__golgi_bfa.tif", 0.351, 0.388},
    {"neubias_xyzc_16bit__dna_conf_wf.tif", 0.512, 0.499},
    {"neubias_xyzc_16bit__spots.tif", 0.0941, 0.4},
    {"oiffile_test.oib", 0.1763, -1},
    {"pims_nd2_cluster.nd2", 0.1678, 0.5},
};

void ExpectNear(double got, double want, const std::string &what) {
    // Half a unit of the manifest's last digit (3 significant digits: 0.351 for 0.3514).
    EXPECT_NEAR(got, want, want * 2e-3 + 5e-5) << what;
}

class RealData : public ::testing::TestWithParam<Expected> {};

TEST_P(RealData, MatchesManifestAndIndependentChecksum) {
    std::string dir = testing::DataDir();
    if (dir.empty()) FLUORAY_SKIP_WITHOUT_SHARED("FLUORAY_DATA_DIR (shared/data) absent");
    const Expected &e = GetParam();
    Dataset d = ReadDataset(dir + "/" + e.file);
    EXPECT_EQ(d.info.size, glm::ivec3(e.x, e.y, e.z));
    EXPECT_EQ(d.info.channels, e.c);
    EXPECT_EQ(d.info.frames, e.t);
    EXPECT_EQ(d.info.type, e.type);
    ASSERT_EQ(d.volumes.size(), size_t(e.c) * size_t(e.t));
    uint64_t sum = 0, weighted = 0, i = 0;
    for (int t = 0; t < d.info.frames; ++t)
        for (int c = 0; c < d.info.channels; ++c) {
            const Volume &v = d.At(c, t);
            const size_t n = v.VoxelCount();
            for (size_t k = 0; k < n; ++k) {
                uint64_t val =
                    v.type == VoxelType::U8 ? v.Data<uint8_t>()[k] : v.Data<uint16_t>()[k];
                sum += val;
                weighted += (++i) * val;
            }
        }
    EXPECT_EQ(sum, e.sum);
    EXPECT_EQ(weighted, e.weighted);
    for (const ExpectedSpacing &s : kSpacing)
        if (std::string(s.file) == e.file) {
            EXPECT_TRUE(d.info.spacingFromFile);
            ExpectNear(d.info.spacing.x, s.xy, "x spacing");
            ExpectNear(d.info.spacing.y, s.xy, "y spacing");
            if (s.z > 0) ExpectNear(d.info.spacing.z, s.z, "z spacing");
        }
}

INSTANTIATE_TEST_SUITE_P(SharedData, RealData, ::testing::ValuesIn(kExpected),
                         [](const ::testing::TestParamInfo<Expected> &info) {
                             std::string n = info.param.file;
                             for (char &ch : n)
                                 if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                             return n;
                         });

// Format-specific metadata of the confocal formats (MANIFEST descriptions).
TEST(RealDataMetadata, ConfocalFormats) {
    std::string dir = testing::DataDir();
    if (dir.empty()) FLUORAY_SKIP_WITHOUT_SHARED("FLUORAY_DATA_DIR (shared/data) absent");
    // ND2: 12-bit in uint16; plane 1 named '5-FAM/pH 9.0'; lasers 488 and 561 nm.
    Dataset nd2 = ReadDataset(dir + "/pims_nd2_cluster.nd2");
    EXPECT_EQ(nd2.info.format, "nd2");
    EXPECT_EQ(nd2.info.bitsUsed, 12);
    EXPECT_EQ(nd2.At(0, 0).headerMax, 4095.0f);
    EXPECT_EQ(nd2.info.channelInfo[0].name, "5-FAM/pH 9.0");
    EXPECT_EQ(nd2.info.channelInfo[0].excitationNm, 488.0);
    EXPECT_EQ(nd2.info.channelInfo[1].excitationNm, 561.0);
    // OIB: 12-bit in uint16, values [0..820].
    Dataset oib = ReadDataset(dir + "/oiffile_test.oib");
    EXPECT_EQ(oib.info.bitsUsed, 12);
    EXPECT_EQ(oib.At(0, 0).dataMax, 820.0f);
    // CZI: 2 scenes; scene 1 is another 2-plane 251x251 stack; values [10142..20314].
    Dataset czi = ReadDataset(dir + "/neubias_xyz__multiple_images.czi");
    EXPECT_EQ(czi.At(0, 0).dataMin, 10142.0f);
    EXPECT_EQ(czi.At(0, 0).dataMax, 20314.0f);
    bool twoScenes = false;
    for (auto &[k, v] : czi.info.extra) twoScenes |= k == "scenes" && v == "2";
    EXPECT_TRUE(twoScenes);
    ReadOptions o;
    o.seriesIndex = 1;
    Dataset s1 = ReadDataset(dir + "/neubias_xyz__multiple_images.czi", o);
    EXPECT_EQ(s1.info.size, glm::ivec3(251, 251, 2));
    // OME-TIFF: channel 'Bright', values [3249..4168].
    Dataset ome = ReadDataset(dir + "/aicsimageio_s_1_t_1_c_1_z_1.ome.tiff");
    EXPECT_EQ(ome.info.format, "ome-tiff");
    EXPECT_EQ(ome.info.channelInfo[0].name, "Bright");
    EXPECT_EQ(ome.At(0, 0).dataMin, 3249.0f);
}

}  // namespace
}  // namespace fluoray
