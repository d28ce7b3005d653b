// Regression corpus: small broken files in tests/io/corpus/, each read by its format's
// reader; each must fail with fluoray::Error naming the file and containing the message
// below. Inputs found by scripts/fuzz.sh go here too (once fixed), with their message.
#include <functional>

#include <gtest/gtest.h>

#include "io/czi.h"
#include "io/io_test_util.h"
#include "io/lif.h"
#include "io/lsm.h"
#include "io/mrc.h"
#include "io/nd2.h"
#include "io/nrrd.h"
#include "io/oib.h"
#include "io/ome_tiff.h"
#include "io/pvxml.h"
#include "io/slices.h"

namespace fluoray {
namespace {

struct CorpusCase {
    const char *file;
    Dataset (*read)(const std::string &, const ReadOptions &);
    const char *message;
};

const CorpusCase kCorpus[] = {
    {"nrrd_bad_magic.bin", ReadNrrd, "not a NRRD file"},
    {"nrrd_truncated_raw.bin", ReadNrrd, "truncated: raw data need 48 bytes"},
    {"nrrd_sizes_overflow.bin", ReadNrrd, "dimensions overflow"},
    {"nrrd_gzip_ratio.bin", ReadNrrd, "gzip bytes can hold"},
    {"nrrd_bad_gzip.bin", ReadNrrd, "corrupt zlib/gzip data"},
    {"czi_bad_magic.bin", ReadCzi, "not a CZI file"},
    {"czi_directory_past_end.bin", ReadCzi, "lies past the end"},
    {"czi_entry_count.bin", ReadCzi, "directory claims 2147483647 entries"},
    {"nd2_bad_magic.bin", ReadNd2, "not an ND2 file"},
    {"nd2_no_chunk_map.bin", ReadNd2, "no chunk map signature"},
    {"nd2_map_past_end.bin", ReadNd2, "lies past the end"},
    {"oib_bad_signature.bin", ReadOib, "not an OLE2 compound file"},
    {"oib_fat_past_end.bin", ReadOib, "FAT sector at offset"},
    {"ome_bad_xml.bin", ReadOmeTiff, "OME-XML does not parse"},
    {"lsm_bad_magic.bin", ReadLsm, "CZ_LSMINFO has bad magic"},
    {"mrc_truncated.bin", ReadMrc, "truncated: 8x8x8 mode 2 data need 2048 bytes"},
    {"mrc_complex_mode.bin", ReadMrc, "complex Fourier-space data"},
    {"mrc_bad_axes.bin", ReadMrc, "is not a permutation of 1, 2, 3"},
    {"jpeg_truncated.bin", ReadPlaneImageFile, "corrupt JPEG data"},
    {"png_bad_idat.bin", ReadPlaneImageFile, "cannot read PNG: IDAT"},
    {"lif_block_past_end.bin", ReadLif, "truncated: memory block MemBlock_1"},
    {"lif_bad_xml.bin", ReadLif, "XML header does not parse"},
    {"lif_size_contradicts.bin", ReadLif, "address 16 bytes, its memory holds 12"},
    {"pvxml_bad_xml.bin", ReadPvxml, "XML does not parse"},
    {"pvxml_missing_plane.bin", ReadPvxml, "pvxml_missing_plane.ome.tif (channel 1) is missing"},
};

class Corpus : public ::testing::TestWithParam<CorpusCase> {};

TEST_P(Corpus, FailsWithItsMessage) {
    const CorpusCase &c = GetParam();
    std::string path = std::string(FLUORAY_SOURCE_DIR) + "/tests/io/corpus/" + c.file;
    ASSERT_TRUE(testing::FileExistsForTest(path)) << path;
    EXPECT_TRUE(testing::ThrowsWith([&] { c.read(path, {}); }, path + ": "));
    EXPECT_TRUE(testing::ThrowsWith([&] { c.read(path, {}); }, c.message));
}

INSTANTIATE_TEST_SUITE_P(Broken, Corpus, ::testing::ValuesIn(kCorpus),
                         [](const ::testing::TestParamInfo<CorpusCase> &info) {
                             std::string n = info.param.file;
                             for (char &ch : n)
                                 if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                             return n;
                         });

}  // namespace
}  // namespace fluoray
