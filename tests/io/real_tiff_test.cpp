// ReadTiffStack on the real files in FLUORAY_DATA_DIR (shared/data), skipped when the
// folder is absent. Shapes, dtypes and the "Values [a..b]" ranges come from MANIFEST.tsv,
// whose author determined them independently of fluoray (with tifffile/numpy on the
// original files); sources and licences are listed there per file (NEUBIAS
// training-resources CC-BY-4.0, StarDist BSD-3, napari-stress BSD-3, BigDataProcessor2
// BSD-style, pycudadecon MIT, BioImageAnalysisNotebooks CC-BY-4.0/BSD-3, SCIFIO BSD-2).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "io/format.h"
#include "io/tiff.h"
#include "shared_data.h"

namespace fluoray {
namespace {

const std::string kDataDir = FLUORAY_DATA_DIR;

// Each file on its own: the manifest's shapes are per file ("folder = ..." notes aside).
Dataset ReadOne(const std::string &name) {
    ReadOptions options;
    options.series = false;
    return ReadDataset(kDataDir + "/" + name, options);
}

bool HaveData() {
    return std::filesystem::exists(kDataDir + "/MANIFEST.tsv");
}

struct ManifestRow {
    std::string filename, format, shapeAxes, dtype, description;
};

std::vector<ManifestRow> ReadManifest() {
    std::vector<ManifestRow> rows;
    std::ifstream in(kDataDir + "/MANIFEST.tsv");
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
        std::vector<std::string> f;
        std::stringstream ss(line);
        std::string cell;
        while (std::getline(ss, cell, '\t')) f.push_back(cell);
        if (f.size() < 10) continue;
        rows.push_back({f[0], f[4], f[5], f[6], f[9]});
    }
    return rows;
}

// Plain and ImageJ TIFFs; OME-TIFF, LSM and TIFFs inside other containers (OIB) have
// readers of their own.
bool IsStackTiff(const ManifestRow &r) {
    auto ends = [](const std::string &s, const std::string &e) {
        return s.size() >= e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
    };
    return (ends(r.filename, ".tif") || ends(r.filename, ".tiff")) &&
           r.format.find("OME") == std::string::npos && r.format.find("LSM") == std::string::npos &&
           r.format.find("TIFF") != std::string::npos;
}

// "45x2x130x133 (ZCYX)" → sizes by axis letter (the file's own shape, before any
// "folder = ..." note).
std::map<char, int> ParseShape(const std::string &shapeAxes) {
    std::map<char, int> out;
    std::vector<int> dims;
    size_t i = 0;
    while (i < shapeAxes.size() &&
           (std::isdigit((unsigned char)shapeAxes[i]) || shapeAxes[i] == 'x')) {
        size_t j = i;
        while (j < shapeAxes.size() && std::isdigit((unsigned char)shapeAxes[j])) ++j;
        dims.push_back(std::stoi(shapeAxes.substr(i, j - i)));
        i = j + (j < shapeAxes.size() && shapeAxes[j] == 'x' ? 1 : 0);
        if (j < shapeAxes.size() && shapeAxes[j] == ' ') break;
    }
    size_t open = shapeAxes.find('(');
    std::string axes;
    for (size_t k = open + 1; k < shapeAxes.size() && std::isalpha((unsigned char)shapeAxes[k]);
         ++k)
        axes += shapeAxes[k];
    EXPECT_EQ(axes.size(), dims.size()) << shapeAxes;
    for (size_t k = 0; k < std::min(axes.size(), dims.size()); ++k) out[axes[k]] = dims[k];
    return out;
}

bool ParseValues(const std::string &description, double *lo, double *hi) {
    size_t at = description.find("Values [");
    if (at == std::string::npos) return false;
    return std::sscanf(description.c_str() + at, "Values [%lf..%lf]", lo, hi) == 2;
}

TEST(RealTiff, DnaConfocalHyperstack) {
    if (!HaveData()) FLUORAY_SKIP_WITHOUT_SHARED("no real data at " << kDataDir);
    // NEUBIAS training-resources, CC-BY-4.0.
    Dataset d = ReadOne("neubias_xyzc_16bit__dna_conf_wf.tif");
    EXPECT_EQ(d.info.format, "imagej-tiff");
    EXPECT_EQ(d.info.size, glm::ivec3(133, 130, 45));
    EXPECT_EQ(d.info.channels, 2);
    EXPECT_EQ(d.info.frames, 1);
    EXPECT_EQ(d.info.type, VoxelType::U16);
    EXPECT_EQ(d.info.unit, "um");
    EXPECT_TRUE(d.info.spacingFromFile);
    EXPECT_NEAR(d.info.spacing.x, 0.512, 1e-3);
    EXPECT_NEAR(d.info.spacing.y, 0.512, 1e-3);
    EXPECT_NEAR(d.info.spacing.z, 0.499, 1e-3);
}

TEST(RealTiff, PaletteBeadsAreRawIndices) {
    if (!HaveData()) FLUORAY_SKIP_WITHOUT_SHARED("no real data at " << kDataDir);
    // BioImageAnalysisNotebooks, CC-BY-4.0 / BSD-3. The manifest gives values 1..156: the
    // stored indices, not the colour map's 16-bit entries.
    Dataset d = ReadOne("bian_Bead_Image1_crop.tif");
    ASSERT_EQ(d.info.channels, 1);
    EXPECT_EQ(d.info.type, VoxelType::U8);
    EXPECT_EQ(d.At(0, 0).dataMin, 1.0f);
    EXPECT_EQ(d.At(0, 0).dataMax, 156.0f);
}

TEST(RealTiff, EveryStackTiffInTheManifestMatchesShapeTypeAndRange) {
    if (!HaveData()) FLUORAY_SKIP_WITHOUT_SHARED("no real data at " << kDataDir);
    int checked = 0;
    for (const ManifestRow &r : ReadManifest()) {
        if (!IsStackTiff(r)) continue;
        SCOPED_TRACE(r.filename);
        Dataset d;
        try {
            d = ReadOne(r.filename);
        } catch (const Error &e) {
            ADD_FAILURE() << e.what();
            continue;
        }
        std::map<char, int> shape = ParseShape(r.shapeAxes);
        EXPECT_EQ(d.info.size.x, shape['X']);
        EXPECT_EQ(d.info.size.y, shape['Y']);
        EXPECT_EQ(d.info.size.z, shape.count('Z') ? shape['Z'] : 1);
        EXPECT_EQ(d.info.channels, shape.count('C') ? shape['C'] : 1);
        EXPECT_EQ(d.info.frames, shape.count('T') ? shape['T'] : 1);
        EXPECT_EQ(VoxelTypeName(d.info.type), r.dtype == "uint8"    ? std::string("u8")
                                              : r.dtype == "uint16" ? std::string("u16")
                                                                    : r.dtype);
        double lo, hi;
        if (ParseValues(r.description, &lo, &hi)) {
            float dataMin = d.volumes[0].dataMin, dataMax = d.volumes[0].dataMax;
            for (const Volume &v : d.volumes)
                dataMin = std::min(dataMin, v.dataMin), dataMax = std::max(dataMax, v.dataMax);
            EXPECT_EQ(dataMin, lo);
            EXPECT_EQ(dataMax, hi);
        }
        ++checked;
    }
    EXPECT_GE(checked, 10);  // the manifest lists 15 such files
}

}  // namespace
}  // namespace fluoray
