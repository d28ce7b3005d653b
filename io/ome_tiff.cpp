#include "io/ome_tiff.h"

#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <set>

#include <pugixml.hpp>

#include "core/error.h"
#include "core/text.h"
#include "io/decompress.h"
#include "io/plane_copy.h"
#include "io/samples.h"

namespace fluoray {

namespace {

// OME-XML may carry a namespace prefix ("ome:Pixels"); match local names.
const char *LocalName(const pugi::xml_node &n) {
    const char *name = n.name();
    const char *colon = std::strrchr(name, ':');
    return colon ? colon + 1 : name;
}

pugi::xml_node Child(const pugi::xml_node &n, const char *local) {
    for (pugi::xml_node c : n.children())
        if (std::strcmp(LocalName(c), local) == 0) return c;
    return {};
}

std::vector<pugi::xml_node> Children(const pugi::xml_node &n, const char *local) {
    std::vector<pugi::xml_node> out;
    for (pugi::xml_node c : n.children())
        if (std::strcmp(LocalName(c), local) == 0) out.push_back(c);
    return out;
}

bool ParseOmeType(const std::string &t, SampleType *out) {
    static const std::pair<const char *, SampleType> kTypes[] = {
        {"uint8", SampleType::U8},  {"int8", SampleType::I8},    {"uint16", SampleType::U16},
        {"int16", SampleType::I16}, {"uint32", SampleType::U32}, {"int32", SampleType::I32},
        {"float", SampleType::F32}, {"double", SampleType::F64},
    };
    for (auto &[name, type] : kTypes)
        if (t == name) return *out = type, true;
    return false;
}

double Attr(const pugi::xml_node &n, const char *name, double fallback = 0.0) {
    double d;
    return ParseDouble(n.attribute(name).as_string(), &d) ? d : fallback;
}

// Wavelengths in OME default to nm.
double Nanometres(const pugi::xml_node &n, const char *name) {
    double v = Attr(n, name);
    std::string unit = n.attribute((std::string(name) + "Unit").c_str()).as_string();
    double um;
    if (!unit.empty() && ToMicrons(unit, &um)) v *= um * 1000.0;
    return v;
}

}  // namespace

bool IsOmeTiff(const TiffFile &file) {
    if (file.PageCount() < 1) return false;
    const std::string &d = file.Page(0).imageDescription;
    return d.find("<OME") != std::string::npos;
}

Dataset ReadOmeTiff(const std::string &path, const ReadOptions &options) {
    auto first = std::make_unique<TiffFile>(path);
    if (!IsOmeTiff(*first)) throw FileError(path, "no OME-XML in the first page's description");

    // Step 1: the XML and the first image's Pixels.
    const std::string &xml = first->Page(0).imageDescription;
    pugi::xml_document doc;
    pugi::xml_parse_result r = doc.load_buffer(xml.data(), xml.size());
    if (!r)
        throw FileError(path, std::string("OME-XML does not parse: ") + r.description() +
                                  " at offset " + std::to_string(r.offset));
    pugi::xml_node ome;
    for (pugi::xml_node c : doc.children())
        if (std::strcmp(LocalName(c), "OME") == 0) ome = c;
    pugi::xml_node pixels = Child(Child(ome, "Image"), "Pixels");
    if (!pixels) throw FileError(path, "OME-XML has no Image/Pixels");
    auto size = [&](const char *name) {
        double v = Attr(pixels, name, -1);
        if (!(v >= 1 && v <= double(1 << 30)) || v != std::floor(v))
            throw FileError(path, std::string("OME-XML: bad ") + name + " \"" +
                                      pixels.attribute(name).as_string() + "\"");
        return int64_t(v);
    };
    const int64_t sx = size("SizeX"), sy = size("SizeY"), sz = size("SizeZ"), sc = size("SizeC"),
                  st = size("SizeT");
    std::string order = pixels.attribute("DimensionOrder").as_string();
    if (order.size() != 5 || order.compare(0, 2, "XY") != 0 ||
        order.find('Z') == std::string::npos || order.find('C') == std::string::npos ||
        order.find('T') == std::string::npos)
        throw FileError(path, "OME-XML: bad DimensionOrder \"" + order + "\"");
    SampleType type;
    std::string typeName = pixels.attribute("Type").as_string();
    if (!ParseOmeType(typeName, &type))
        throw FileError(path, "OME-XML: pixel type \"" + typeName + "\" not supported");

    // Samples per pixel > 1 (RGB) fold several channels into one plane.
    const int spp = std::max(1, first->Page(0).samplesPerPixel);
    if (sc % spp != 0) throw FileError(path, "OME-XML: SizeC not a multiple of samples per pixel");
    const int64_t planeC = sc / spp;
    const int64_t planes = sz * planeC * st;
    // Plane index of (z, c, t) in DimensionOrder (its 3rd letter varies fastest).
    auto planeIndex = [&](int64_t z, int64_t c, int64_t t) {
        int64_t idx = 0;
        for (int k = 4; k >= 2; --k) {
            char a = order[size_t(k)];
            int64_t n = a == 'Z' ? sz : a == 'C' ? planeC : st;
            int64_t v = a == 'Z' ? z : a == 'C' ? c : t;
            idx = idx * n + v;
        }
        return idx;
    };
    auto planeCoords = [&](int64_t idx, int64_t *z, int64_t *c, int64_t *t) {
        for (int k = 2; k <= 4; ++k) {
            char a = order[size_t(k)];
            int64_t n = a == 'Z' ? sz : a == 'C' ? planeC : st;
            (a == 'Z' ? *z : a == 'C' ? *c : *t) = idx % n;
            idx /= n;
        }
    };

    // Step 2: which file and page holds each plane.
    struct Where {
        int file = -1, page = -1;
    };
    std::vector<Where> where(size_t(std::min<int64_t>(planes, int64_t(1) << 26)));
    if (planes > int64_t(where.size())) throw FileError(path, "OME-XML: too many planes");
    std::vector<std::unique_ptr<TiffFile>> files;
    std::map<std::string, int> fileIndex;
    files.push_back(std::move(first));
    fileIndex[BaseName(path)] = 0;
    std::vector<pugi::xml_node> tiffData = Children(pixels, "TiffData");
    // A renamed single-file OME-TIFF still names its old self: a UUID equal to the OME
    // element's own, or one file name used throughout that is not present, means this file.
    const std::string selfUuid = ome.attribute("UUID").as_string();
    std::set<std::string> namedFiles;
    for (const pugi::xml_node &td : tiffData)
        if (pugi::xml_node u = Child(td, "UUID"))
            namedFiles.insert(u.attribute("FileName").as_string());
    if (tiffData.empty()) {
        for (int64_t i = 0; i < planes && i < files[0]->PageCount(); ++i)
            where[size_t(i)] = {0, int(i)};
    }
    for (const pugi::xml_node &td : tiffData) {
        int f = 0;
        pugi::xml_node uuid = Child(td, "UUID");
        std::string fileName = uuid.attribute("FileName").as_string();
        const bool self = (!selfUuid.empty() && Trim(uuid.text().as_string()) == selfUuid) ||
                          (namedFiles.size() == 1 && !FileExists(DirName(path) + fileName));
        if (!fileName.empty() && fileName != BaseName(path) && !self) {
            auto it = fileIndex.find(fileName);
            if (it == fileIndex.end()) {
                std::string other = DirName(path) + fileName;
                if (fileName.find('/') != std::string::npos || !FileExists(other))
                    throw FileError(path, "missing file \"" + fileName +
                                              "\" named by the OME-XML (multi-file OME-TIFF)");
                files.push_back(std::make_unique<TiffFile>(other));
                it = fileIndex.emplace(fileName, int(files.size() - 1)).first;
            }
            f = it->second;
        }
        int64_t ifd = int64_t(Attr(td, "IFD", 0));
        int64_t z0 = int64_t(Attr(td, "FirstZ", 0)), c0 = int64_t(Attr(td, "FirstC", 0)),
                t0 = int64_t(Attr(td, "FirstT", 0));
        if (ifd < 0 || z0 < 0 || c0 < 0 || t0 < 0 || z0 >= sz || c0 >= planeC || t0 >= st)
            throw FileError(path, "OME-XML: TiffData outside the image");
        int64_t count = td.attribute("PlaneCount") ? int64_t(Attr(td, "PlaneCount", 0))
                                                   : (td.attribute("IFD") ? 1 : planes);
        int64_t start = planeIndex(z0, c0, t0);
        for (int64_t k = 0; k < count && start + k < planes; ++k) {
            if (ifd + k >= files[size_t(f)]->PageCount())
                throw FileError(files[size_t(f)]->Name(),
                                "OME-XML names IFD " + std::to_string(ifd + k) + ", the file has " +
                                    std::to_string(files[size_t(f)]->PageCount()) + " pages");
            where[size_t(start + k)] = {f, int(ifd + k)};
        }
    }
    for (int64_t i = 0; i < planes; ++i) {
        if (where[size_t(i)].page < 0) {
            int64_t z = 0, c = 0, t = 0;
            planeCoords(i, &z, &c, &t);
            throw FileError(path, "OME-XML: no page for plane Z=" + std::to_string(z) +
                                      " C=" + std::to_string(c) + " T=" + std::to_string(t));
        }
        const Where &w = where[size_t(i)];
        files[size_t(w.file)]->CheckPageData(w.page);
    }

    // Step 3: metadata.
    Dataset dataset;
    DatasetInfo &info = dataset.info;
    info.path = path;
    info.format = "ome-tiff";
    const char *axes[3] = {"PhysicalSizeX", "PhysicalSizeY", "PhysicalSizeZ"};
    for (int a = 0; a < 3; ++a) {
        double v = Attr(pixels, axes[a]);
        if (!(v > 0.0 && std::isfinite(v))) continue;
        std::string unit = pixels.attribute((std::string(axes[a]) + "Unit").c_str()).as_string();
        double scale = 1.0;
        if (!unit.empty() && !ToMicrons(unit, &scale)) scale = 1.0;
        info.spacing[a] = v * scale;
        info.spacingFromFile = true;
    }
    int significant = int(Attr(pixels, "SignificantBits", 0));
    if (type == SampleType::U16 && significant > 0 && significant < 16) info.bitsUsed = significant;
    uint64_t budget = 0;
    for (auto &f : files) budget += MaxInflatedBytes(f->FileSize());
    AllocateDataset(path, glm::ivec3(int(sx), int(sy), int(sz)), int(sc), int(st), type, budget,
                    &dataset);
    info.channelInfo.resize(size_t(sc));
    std::vector<pugi::xml_node> chans = Children(pixels, "Channel");
    for (size_t c = 0; c < chans.size() && c < size_t(sc); ++c) {
        ChannelInfo &ci = info.channelInfo[c];
        ci.name = chans[c].attribute("Name").as_string();
        ci.emissionNm = Nanometres(chans[c], "EmissionWavelength");
        ci.excitationNm = Nanometres(chans[c], "ExcitationWavelength");
        if (chans[c].attribute("Color")) {
            // A signed 32-bit RGBA integer.
            uint32_t rgba = uint32_t(chans[c].attribute("Color").as_llong());
            ci.color =
                glm::vec3(float(rgba >> 24), float((rgba >> 16) & 255), float((rgba >> 8) & 255)) /
                255.0f;
            ci.hasColor = true;
        }
    }

    // Step 4: the planes, straight from a single file when every plane is stored as the
    // volumes hold it (io/span_reader.h), else decoded page by page.
    std::vector<FileSpan> spans;
    bool direct = files.size() == 1;
    const uint64_t planeBytes = uint64_t(sx) * uint64_t(sy) * VoxelBytes(StorageType(type));
    for (int64_t i = 0; direct && i < planes; ++i) {
        int64_t z = 0, c = 0, t = 0;
        planeCoords(i, &z, &c, &t);
        const Where &w = where[size_t(i)];
        const TiffFile &f = *files[size_t(w.file)];
        for (int s = 0; direct && s < spp; ++s)
            direct = TiffSampleType(f, w.page) == type &&
                     AppendPageSpans(f, w.page, s,
                                     size_t(t) * size_t(sc) + size_t(c) * size_t(spp) + size_t(s),
                                     uint64_t(z) * planeBytes, &spans);
    }
    if (direct) ReadSpans(files[0]->Name(), spans, &dataset);
    std::vector<uint8_t> scratch;
    for (int64_t i = 0; !direct && i < planes; ++i) {
        int64_t z = 0, c = 0, t = 0;
        planeCoords(i, &z, &c, &t);
        const Where &w = where[size_t(i)];
        const TiffFile &f = *files[size_t(w.file)];
        if (TiffSampleType(f, w.page) != type)
            throw FileError(f.Name(),
                            "page " + std::to_string(w.page) + " is not of type " + typeName);
        DecodeTiffPage(f, w.page, &scratch);
        for (int s = 0; s < spp; ++s)
            CopyPageSample(f, w.page, scratch, s, &dataset.At(int(c) * spp + s, int(t)), int(z));
    }
    info.extra.emplace_back("dimension order", order);
    info.extra.emplace_back("ome type", typeName);
    if (files.size() > 1) info.extra.emplace_back("ome files", std::to_string(files.size()));
    FinishDataset(&dataset, options, !direct);
    return dataset;
}

}  // namespace fluoray
