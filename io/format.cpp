// Format detection and the reader table. To add a format: write its reader
// (Dataset ReadX(const std::string &path, const ReadOptions &)), add a line to kReaders,
// and, if its files have a magic number, a line to kMagics (else an extension line).
#include "io/format.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>

#include "core/error.h"
#include "core/text.h"
#include "io/czi.h"
#include "io/ims.h"
#include "io/lif.h"
#include "io/lof.h"
#include "io/lsm.h"
#include "io/mrc.h"
#include "io/nd2.h"
#include "io/nrrd.h"
#include "io/oib.h"
#include "io/oif.h"
#include "io/ome_tiff.h"
#include "io/ome_zarr.h"
#include "io/pvxml.h"
#include "io/series.h"
#include "io/slices.h"
#include "io/tiff.h"

namespace fluoray {

namespace {

// TIFF-based files: plain and ImageJ stacks today.
Dataset ReadTiffDataset(const std::string &path, const ReadOptions &options) {
    // OME-XML in page 0's description → OME-TIFF; a CZ_LSMINFO tag (34412) → LSM.
    // A plain stack is read from the file opened here: its directories are walked once.
    TiffFile file(path);
    if (IsOmeTiff(file)) return ReadOmeTiff(path, options);
    if (IsLsm(file)) return ReadLsm(path, options);
    return ReadTiffStack(file, options);
}

struct FormatReader {
    const char *format;
    Dataset (*read)(const std::string &path, const ReadOptions &options);
};

// One line per format ReadDataset can read.
const FormatReader kReaders[] = {
    {"tiff", ReadTiffDataset},
    {"nrrd", ReadNrrd},
    {"czi", ReadCzi},
    {"nd2", ReadNd2},
    {"oib", ReadOib},
    {"oif", ReadOif},
    {"mrc", ReadMrc},  // MRC2014 / CCP4 maps
    {"png", ReadPlaneImageFile},
    {"lif", ReadLif},
    {"lof", ReadLof},
    {"pvxml", ReadPvxml},
    {"jpeg", ReadPlaneImageFile},
    {"ims", ReadIms},           // Imaris (HDF5)
    {"ome-zarr", ReadOmeZarr},  // a directory store
};

struct Magic {
    const char *format;
    size_t offset;
    const char *bytes;
    size_t size;
};

const Magic kMagics[] = {
    {"tiff", 0, "II*\0", 4},
    {"tiff", 0, "MM\0*", 4},  // classic TIFF
    {"tiff", 0, "II+\0", 4},
    {"tiff", 0, "MM\0+", 4},  // BigTIFF
    {"nrrd", 0, "NRRD", 4},
    {"czi", 0, "ZISRAWFILE", 10},
    {"oib", 0, "\xD0\xCF\x11\xE0\xA1\xB1\x1A\xE1", 8},  // OLE2 compound file
    {"nd2", 0, "\xDA\xCE\xBE\x0A", 4},
    // Leica LOF: a LIF-style header block whose text is "LMS_Object_File" (UTF-16LE).
    {"lof", 13, "L\0M\0S\0_\0O\0b\0j\0e\0c\0t\0_\0F\0i\0l\0e\0", 30},
    {"lif", 0, "\x70\0\0\0", 4},  // Leica LIF: the header block's 0x70 (then 0x2A at byte 8)
    {"png", 0, "\x89PNG\r\n\x1a\n", 8},
    {"jpeg", 0, "\xFF\xD8\xFF", 3},
    {"mrc", 208, "MAP ", 4},             // MRC2014; older maps are known by their extension
    {"ims", 0, "\x89HDF\r\n\x1a\n", 8},  // HDF5: fluoray reads Imaris files
};

// Lower-case extensions (longest first where one ends another).
const std::pair<const char *, const char *> kExtensions[] = {
    {".ome.tiff", "tiff"}, {".ome.tif", "tiff"}, {".tiff", "tiff"}, {".tif", "tiff"},
    {".btf", "tiff"},      {".lsm", "tiff"},     {".nrrd", "nrrd"}, {".nhdr", "nrrd"},
    {".czi", "czi"},       {".oib", "oib"},      {".oif", "oif"},   {".nd2", "nd2"},
    {".mrcs", "mrc"},      {".mrc", "mrc"},      {".map", "mrc"},   {".rec", "mrc"},
    {".st", "mrc"},        {".png", "png"},      {".jpg", "jpeg"},  {".jpeg", "jpeg"},
    {".lif", "lif"},       {".lof", "lof"},      {".xml", "pvxml"},  // the one XML data format read
    {".ims", "ims"},
};

}  // namespace

void SelectSeries(const std::string &selection, ReadOptions *o) {
    if (selection.empty()) return;
    if (Trim(selection).empty()) throw Error("series: \"" + selection + "\" names no series");
    int64_t index = 0;
    if (ParseInt64(selection, &index)) {
        if (index < 0 || index > (int64_t(1) << 30))
            throw Error("series: " + selection + " is not a series index");
        o->seriesIndex = int(index);
        o->seriesName.clear();
    } else {
        o->seriesIndex = 0;
        o->seriesName = selection;
    }
}

constexpr char kSeriesSeparator = '\x1f';

std::string DatasetAddress(const std::string &file, const std::string &series) {
    return series.empty() ? file : file + kSeriesSeparator + series;
}

void SplitDatasetAddress(const std::string &address, std::string *file, std::string *series) {
    const size_t at = address.find(kSeriesSeparator);
    *file = address.substr(0, at);
    *series = at == std::string::npos ? "" : address.substr(at + 1);
}

std::string ResolveDatasetAddress(const std::string &address, ReadOptions *options) {
    std::string path, series;
    SplitDatasetAddress(address, &path, &series);
    SelectSeries(series, options);
    return path;
}

std::string DetectFormat(const std::string &path) {
    if (IsZarrPath(path)) return "ome-zarr";  // a directory, or its .zattrs / zarr.json
    char head[212] = {};                      // the farthest magic ends at byte 212 (MRC)
    size_t got = 0;
    {
        std::ifstream in(path, std::ios::binary);
        if (in) {
            in.read(head, sizeof head);
            got = size_t(in.gcount());
        }
    }
    for (const Magic &m : kMagics)
        if (got >= m.offset + m.size && std::memcmp(head + m.offset, m.bytes, m.size) == 0)
            return m.format;
    // PrairieView's XML: its root element within the first bytes.
    if (std::string(head, got).find("<PVScan") != std::string::npos) return "pvxml";
    std::string lower = Lower(path);
    for (const auto &[ext, format] : kExtensions) {
        size_t n = std::strlen(ext);
        if (lower.size() >= n && lower.compare(lower.size() - n, n, ext) == 0) return format;
    }
    return "";
}

void ApplySpacingDefaults(Dataset &ds) {
    DatasetInfo &info = ds.info;
    if (info.spacingFromFile) return;
    std::string calibrated;
    for (const auto &[k, v] : info.extra)
        if (k == "calibrated") calibrated = v;
    const glm::dvec3 spec(1.0, 1.0, 3.0);
    glm::dvec3 s = info.spacing;
    if (calibrated.find("xy") == std::string::npos) s.x = spec.x, s.y = spec.y;
    if (calibrated.find('z') == std::string::npos) s.z = spec.z;
    info.spacing = s;
    for (Volume &v : ds.volumes) v.spacing = s;
    info.extra.push_back({"spacing",
                          "axes the file does not calibrate take FluoRender's "
                          "default (1, 1, 3)"});
}

namespace {
Dataset ReadDatasetAsStored(const std::string &path, const ReadOptions &options) {
    // An OME-Zarr store is a folder too: its metadata tell it from a folder of slices.
    if (IsZarrPath(path)) return ReadOmeZarr(path, options);
    // A folder, a printf pattern or a .lst list of 2D slices (io/slices.h).
    if (IsSliceStackPath(path)) return ReadSliceStack(path, options);
    {
        std::ifstream in(path, std::ios::binary);
        if (!in) throw FileError(path, "cannot open: " + std::string(std::strerror(errno)));
    }
    // HOOK (series): a file named like a member of a time, channel or plane series
    // (io/series.h) stands for the whole series unless options.series is off.
    if (options.series) {
        std::vector<SeriesMember> members = FindSeries(path);
        if (!members.empty()) return ReadSeries(path, members, options);
    }
    std::string format = DetectFormat(path);
    if (format.empty()) throw FileError(path, "unknown file format");
    for (const FormatReader &r : kReaders)
        if (format == r.format) return r.read(path, options);
    throw FileError(path, "unsupported format \"" + format + "\" (no reader for it yet)");
}
}  // namespace

Dataset ReadDataset(const std::string &address, const ReadOptions &given) {
    ReadOptions options = given;
    const std::string path = ResolveDatasetAddress(address, &options);
    Dataset ds = ReadDatasetAsStored(path, options);
    if (options.defaultSpacing) ApplySpacingDefaults(ds);
    return ds;
}

}  // namespace fluoray
