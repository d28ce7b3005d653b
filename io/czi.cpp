#include "io/czi.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <set>

#include <pugixml.hpp>

#include "core/error.h"
#include "core/text.h"
#include "io/decompress.h"
#include "io/file_bytes.h"
#include "io/jpeg.h"
#include "io/jxr.h"
#include "io/samples.h"
#include "io/span_reader.h"

namespace fluoray {

namespace {

// CZI Structures ------------------------------------------------------------------------
// Every segment starts with a 32-byte header: Id[16] (NUL padded), AllocatedSize and
// UsedSize (int64) of the data that follow.
constexpr uint64_t kSegmentHeader = 32;
constexpr uint64_t kEntryFixed = 32;  // DirectoryEntryDV without its dimension entries
constexpr uint64_t kDimensionEntry = 20;

struct DimensionEntry {
    char name = 0;
    int32_t start = 0, size = 0, storedSize = 0;
};

struct DirectoryEntry {
    int32_t pixelType = 0;
    int64_t filePosition = 0;
    int32_t compression = 0;
    uint8_t pyramidType = 0;
    std::vector<DimensionEntry> dims;

    const DimensionEntry *Dim(char name) const {
        for (const DimensionEntry &d : dims)
            if (d.name == name) return &d;
        return nullptr;
    }
    int32_t Start(char name) const {
        const DimensionEntry *d = Dim(name);
        return d ? d->start : 0;
    }
};

std::string SegmentId(const ByteView &v, uint64_t offset) {
    std::string id = v.String(offset, 16, "segment header");
    id.resize(std::strlen(id.c_str()));
    return id;
}

// Parses a DirectoryEntryDV at `offset`; returns its size in bytes.
uint64_t ParseEntry(const ByteView &v, uint64_t offset, DirectoryEntry *e) {
    if (v.String(offset, 2, "directory entry") != "DV")
        throw FileError(v.Name(), "directory entry at offset " + std::to_string(offset) +
                                      " is not of schema DV");
    e->pixelType = v.I32(offset + 2, "directory entry");
    e->filePosition = v.I64(offset + 6, "directory entry");
    e->compression = v.I32(offset + 18, "directory entry");
    e->pyramidType = v.U8(offset + 22, "directory entry");
    int32_t n = v.I32(offset + 28, "directory entry");
    if (n < 0 || n > 64)
        throw FileError(v.Name(), "directory entry at offset " + std::to_string(offset) + " has " +
                                      std::to_string(n) + " dimensions");
    v.Check(offset + kEntryFixed, uint64_t(n) * kDimensionEntry, "dimension entries");
    e->dims.resize(size_t(n));
    for (int32_t i = 0; i < n; ++i) {
        uint64_t o = offset + kEntryFixed + uint64_t(i) * kDimensionEntry;
        DimensionEntry &d = e->dims[size_t(i)];
        d.name = char(v.U8(o, "dimension entry"));
        d.start = v.I32(o + 4, "dimension entry");
        d.size = v.I32(o + 8, "dimension entry");
        d.storedSize = v.I32(o + 16, "dimension entry");
    }
    return kEntryFixed + uint64_t(n) * kDimensionEntry;
}

struct PixelFormat {
    SampleType type;
    int samples;  // 3 for BGR: each becomes a channel (R, G, B)
    const char *name;
};

PixelFormat PixelFormatOf(const std::string &path, int32_t pixelType) {
    switch (pixelType) {
        case 0:
            return {SampleType::U8, 1, "Gray8"};
        case 1:
            return {SampleType::U16, 1, "Gray16"};
        case 2:
            return {SampleType::F32, 1, "Gray32Float"};
        case 3:
            return {SampleType::U8, 3, "Bgr24"};
        case 4:
            return {SampleType::U16, 3, "Bgr48"};
        case 8:
            return {SampleType::F32, 3, "Bgr96Float"};
        case 12:
            return {SampleType::I32, 1, "Gray32"};
        case 13:
            return {SampleType::F64, 1, "Gray64"};
        default:
            throw FileError(path, "pixel type " + std::to_string(pixelType) + " not supported");
    }
}

const char *CompressionName(int32_t c) {
    switch (c) {
        case 0:
            return "uncompressed";
        case 1:
            return "JPEG";
        case 2:
            return "LZW";
        case 3:
            return "JPEG lossless";
        case 4:
            return "JPEG-XR";
        case 5:
            return "zstd";
        case 6:
            return "zstd (schema 1)";
        default:
            return "unknown";
    }
}

// Decodes one subblock's pixels into `out` (storedX·storedY·bytesPerPixel bytes).
void DecodeSubblock(const std::string &path, const DirectoryEntry &e, const uint8_t *data,
                    uint64_t dataSize, SampleType type, int samples, std::vector<uint8_t> *out) {
    const size_t want = out->size();
    const size_t sampleBytes = SampleBytes(type);
    // Some writers store raw pixels under a compressed label; the size gives them away.
    if (e.compression == 0 || ((e.compression == 5 || e.compression == 6) && dataSize == want)) {
        if (dataSize < want)
            throw FileError(path, "truncated: subblock at offset " +
                                      std::to_string(e.filePosition) + " holds " +
                                      std::to_string(dataSize) + " bytes, needs " +
                                      std::to_string(want));
        std::memcpy(out->data(), data, want);
        return;
    }
    if (e.compression == 5) {
        ZstdExact(path, data, size_t(dataSize), out->data(), want);
        return;
    }
    if (e.compression == 6) {
        // Schema 1: a header (its first byte is its size) of chunks; chunk 1 holds one
        // byte whose bit 0 says the 16-bit samples were split into all low bytes, then
        // all high bytes, before compression.
        if (dataSize < 1) throw FileError(path, "truncated: empty zstd subblock");
        size_t headerSize = data[0];
        if (headerSize < 1 || headerSize > dataSize)
            throw FileError(path, "bad zstd (schema 1) header size " + std::to_string(headerSize));
        bool hiLo = false;
        for (size_t p = 1; p < headerSize;) {
            uint8_t chunk = data[p++];
            if (chunk != 1 || p >= headerSize)
                throw FileError(path, "bad zstd (schema 1) header chunk " + std::to_string(chunk));
            hiLo = (data[p++] & 1) != 0;
        }
        ZstdExact(path, data + headerSize, size_t(dataSize - headerSize), out->data(), want);
        if (hiLo && sampleBytes == 2) {
            std::vector<uint8_t> packed(*out);
            size_t n = want / 2;
            for (size_t i = 0; i < n; ++i) {
                (*out)[2 * i] = packed[i];
                (*out)[2 * i + 1] = packed[n + i];
            }
        }
        return;
    }
    if (e.compression == 1 || e.compression == 4) {
        // An image codec: the decoded image must be the subblock's stored size and pixel
        // type, colour in the file's B, G, R order.
        const int w = e.Dim('X')->storedSize, h = e.Dim('Y')->storedSize;
        const std::string what = "subblock at offset " + std::to_string(e.filePosition);
        const PlaneImage img =
            e.compression == 1
                ? DecodeJpeg(path + ": " + what, data, size_t(dataSize), uint64_t(w) * uint64_t(h))
                : DecodeJxr(path + ": " + what, data, size_t(dataSize), uint64_t(w) * uint64_t(h));
        if (img.width != w || img.height != h || img.channels != samples || img.type != type)
            throw FileError(path, what + ": its " + CompressionName(e.compression) + " image is " +
                                      std::to_string(img.width) + "x" + std::to_string(img.height) +
                                      " with " + std::to_string(img.channels) + " " +
                                      SampleTypeName(img.type) + " sample(s), the subblock " +
                                      std::to_string(w) + "x" + std::to_string(h) + " with " +
                                      std::to_string(samples) + " " + SampleTypeName(type));
        if (img.samples.size() != want) throw FileError(path, what + ": decoded size differs");
        std::memcpy(out->data(), img.samples.data(), want);
        if (samples == 3)  // R, G, B → the file's B, G, R
            for (size_t i = 0; i < want; i += 3 * sampleBytes)
                for (size_t k = 0; k < sampleBytes; ++k)
                    std::swap((*out)[i + k], (*out)[i + 2 * sampleBytes + k]);
        return;
    }
    throw FileError(path, std::string(CompressionName(e.compression)) + " compression (" +
                              std::to_string(e.compression) + ") not supported");
}

double ChildDouble(const pugi::xml_node &n, const char *name) {
    double d = 0.0;
    if (!ParseDouble(n.child(name).text().as_string(), &d)) return 0.0;
    return d;
}

}  // namespace

Dataset ReadCzi(const std::string &path, const ReadOptions &options) {
    MappedFile file(path);
    ByteView v(path, file.Data(), file.Size());
    if (v.Size() < kSegmentHeader + 80 || SegmentId(v, 0) != "ZISRAWFILE")
        throw FileError(path, "not a CZI file (no ZISRAWFILE segment)");

    // Step 1: the file header points at the directory and the metadata.
    const uint64_t fh = kSegmentHeader;
    const int32_t major = v.I32(fh, "file header"), minor = v.I32(fh + 4, "file header");
    const int64_t directoryPos = v.I64(fh + 52, "file header");
    const int64_t metadataPos = v.I64(fh + 60, "file header");

    // Step 2: directory entries, from the directory segment or, when that is missing,
    // from a walk over the subblock segments.
    std::vector<DirectoryEntry> entries;
    if (directoryPos > 0) {
        uint64_t d = uint64_t(directoryPos);
        if (SegmentId(v, d) != "ZISRAWDIRECTORY")
            throw FileError(path, "no ZISRAWDIRECTORY segment at offset " + std::to_string(d));
        int32_t count = v.I32(d + kSegmentHeader, "directory");
        if (count < 0 || uint64_t(count) > v.Size() / kEntryFixed)
            throw FileError(path, "directory claims " + std::to_string(count) + " entries");
        uint64_t o = d + kSegmentHeader + 128;
        entries.resize(size_t(count));
        for (DirectoryEntry &e : entries) o += ParseEntry(v, o, &e);
    } else {
        for (uint64_t o = 0; o + kSegmentHeader <= v.Size();) {
            std::string id = SegmentId(v, o);
            int64_t allocated = v.I64(o + 16, "segment header");
            if (allocated < 0 || uint64_t(allocated) > v.Size() - o - kSegmentHeader) break;
            if (id == "ZISRAWSUBBLOCK") {
                DirectoryEntry e;
                ParseEntry(v, o + kSegmentHeader + 16, &e);
                e.filePosition = int64_t(o);
                entries.push_back(e);
            }
            if (allocated == 0) break;
            o += kSegmentHeader + uint64_t(allocated);
        }
    }

    // Step 3: metadata (scaling, bits, channels, scene names); a missing segment is not an
    // error but XML that does not parse is.
    pugi::xml_document doc;
    pugi::xml_node meta;
    if (metadataPos > 0) {
        uint64_t m = uint64_t(metadataPos);
        if (SegmentId(v, m) != "ZISRAWMETADATA")
            throw FileError(path, "no ZISRAWMETADATA segment at offset " + std::to_string(m));
        int32_t xmlSize = v.I32(m + kSegmentHeader, "metadata segment");
        if (xmlSize < 0) throw FileError(path, "negative metadata size");
        const uint8_t *xml = v.Bytes(m + kSegmentHeader + 256, uint64_t(xmlSize), "metadata XML");
        pugi::xml_parse_result r = doc.load_buffer(xml, size_t(xmlSize));
        if (!r)
            throw FileError(path, std::string("metadata XML does not parse: ") + r.description() +
                                      " at offset " + std::to_string(r.offset));
        meta = doc.child("ImageDocument").child("Metadata");
    }

    // Step 4: the scenes (each a series, named by the metadata's Scene Name when it has
    // one) and the layer-0 subblocks of the chosen one.
    std::set<int32_t> scenes;
    for (const DirectoryEntry &e : entries) scenes.insert(e.Start('S'));
    if (scenes.empty()) throw FileError(path, "no image subblocks");
    std::vector<std::string> sceneNames;
    for (int32_t sc : scenes) {
        std::string name;
        for (pugi::xml_node n : meta.child("Information")
                                    .child("Image")
                                    .child("Dimensions")
                                    .child("S")
                                    .child("Scenes")
                                    .children("Scene"))
            if (n.attribute("Index").as_int(-1) == sc) name = n.attribute("Name").as_string();
        sceneNames.push_back(name.empty() ? "scene " + std::to_string(sc) : name);
    }
    int sceneIndex = options.seriesIndex;
    if (!options.seriesName.empty()) {
        auto it = std::find(sceneNames.begin(), sceneNames.end(), options.seriesName);
        if (it == sceneNames.end())
            throw FileError(path, "no scene named \"" + options.seriesName + "\" (" +
                                      std::to_string(scenes.size()) +
                                      " scenes; fluoray info lists them)");
        sceneIndex = int(it - sceneNames.begin());
    }
    if (sceneIndex < 0 || sceneIndex >= int(scenes.size()))
        throw FileError(path, "scene " + std::to_string(sceneIndex) + " requested, the file has " +
                                  std::to_string(scenes.size()));
    const int32_t sceneStart = *std::next(scenes.begin(), sceneIndex);
    // What `info` lists per scene: the canvas and Z, C, T, M counts of its level-0 subblocks.
    auto sceneShape = [&](int32_t sc) {
        int64_t a[2] = {std::numeric_limits<int64_t>::max(), std::numeric_limits<int64_t>::max()};
        int64_t b[2] = {std::numeric_limits<int64_t>::min(), std::numeric_limits<int64_t>::min()};
        std::set<int32_t> z, c, t, m;
        for (const DirectoryEntry &e : entries) {
            const DimensionEntry *x = e.Dim('X'), *y = e.Dim('Y');
            if (!x || !y || e.Start('S') != sc || e.pyramidType != 0 || x->size != x->storedSize ||
                y->size != y->storedSize)
                continue;
            a[0] = std::min<int64_t>(a[0], x->start),
            b[0] = std::max(b[0], int64_t(x->start) + x->size);
            a[1] = std::min<int64_t>(a[1], y->start),
            b[1] = std::max(b[1], int64_t(y->start) + y->size);
            z.insert(e.Start('Z')), c.insert(e.Start('C')), t.insert(e.Start('T'));
            m.insert(e.Start('M'));
        }
        if (z.empty()) return std::string("no full-resolution subblocks");
        std::string shape = std::to_string(b[0] - a[0]) + "x" + std::to_string(b[1] - a[1]) + "x" +
                            std::to_string(z.size()) + ", " + std::to_string(c.size()) + "c, " +
                            std::to_string(t.size()) + "t";
        if (m.size() > 1) shape += ", " + std::to_string(m.size()) + " tiles";
        return shape;
    };
    std::vector<const DirectoryEntry *> chosen;
    for (const DirectoryEntry &e : entries) {
        const DimensionEntry *x = e.Dim('X'), *y = e.Dim('Y');
        if (!x || !y) throw FileError(path, "subblock without X or Y dimension");
        if (e.pyramidType != 0 || x->size != x->storedSize || y->size != y->storedSize) continue;
        if (e.Start('S') != sceneStart) continue;
        if (x->storedSize <= 0 || y->storedSize <= 0)
            throw FileError(path, "subblock of size " + std::to_string(x->storedSize) + "x" +
                                      std::to_string(y->storedSize));
        chosen.push_back(&e);
    }
    if (chosen.empty()) throw FileError(path, "no full-resolution subblocks in the scene");

    // Step 5: the extent of the canvas and of Z, C, T over the chosen subblocks.
    const PixelFormat pf = PixelFormatOf(path, chosen[0]->pixelType);
    int64_t lo[5], hi[5];  // X, Y, Z, C, T
    std::fill(lo, lo + 5, std::numeric_limits<int64_t>::max());
    std::fill(hi, hi + 5, std::numeric_limits<int64_t>::min());
    std::set<int32_t> compressions;
    for (const DirectoryEntry *e : chosen) {
        if (e->pixelType != chosen[0]->pixelType)
            throw FileError(path, "subblocks of different pixel types");
        compressions.insert(e->compression);
        const DimensionEntry *x = e->Dim('X'), *y = e->Dim('Y');
        int64_t a[5] = {x->start, y->start, e->Start('Z'), e->Start('C'), e->Start('T')};
        int64_t b[5] = {int64_t(x->start) + x->size, int64_t(y->start) + y->size, a[2] + 1,
                        a[3] + 1, a[4] + 1};
        for (int k = 0; k < 5; ++k) lo[k] = std::min(lo[k], a[k]), hi[k] = std::max(hi[k], b[k]);
    }
    int64_t extent[5];
    for (int k = 0; k < 5; ++k) {
        extent[k] = hi[k] - lo[k];
        if (extent[k] <= 0 || extent[k] > int64_t(1) << 30)
            throw FileError(path,
                            "bad extent " + std::to_string(extent[k]) + " along " + "XYZCT"[k]);
    }

    // Step 6: scaling, bits and channels from the metadata.
    Dataset dataset;
    DatasetInfo &info = dataset.info;
    info.path = path;
    info.format = "czi";
    const int channelsPerSubblock = pf.samples;
    const int channels = int(extent[3]) * channelsPerSubblock;
    if (meta) {
        for (pugi::xml_node dist : meta.child("Scaling").child("Items").children("Distance")) {
            std::string id = dist.attribute("Id").as_string();
            double metres = ChildDouble(dist, "Value");
            int axis = id == "X" ? 0 : id == "Y" ? 1 : id == "Z" ? 2 : -1;
            if (axis >= 0 && std::isfinite(metres) && metres > 0.0) {
                info.spacing[axis] = metres * 1e6;
                info.spacingFromFile = true;
            }
        }
        pugi::xml_node image = meta.child("Information").child("Image");
        int bits = image.child("ComponentBitCount").text().as_int(0);
        if (bits > 0 && bits < int(SampleBytes(pf.type)) * 8 && pf.type == SampleType::U16)
            info.bitsUsed = bits;
        info.channelInfo.resize(size_t(channels));
        int c = 0;
        for (pugi::xml_node ch : image.child("Dimensions").child("Channels").children("Channel")) {
            if (c >= int(extent[3])) break;
            ChannelInfo &ci = info.channelInfo[size_t(c * channelsPerSubblock)];
            ci.name = ch.attribute("Name").as_string();
            ci.excitationNm = ChildDouble(ch, "ExcitationWavelength");
            ci.emissionNm = ChildDouble(ch, "EmissionWavelength");
            ++c;
        }
        c = 0;
        for (pugi::xml_node ch :
             meta.child("DisplaySetting").child("Channels").children("Channel")) {
            if (c >= int(extent[3])) break;
            std::string col = ch.child("Color").text().as_string();
            // "#AARRGGBB" or "#RRGGBB".
            if (channelsPerSubblock == 1 && col.size() >= 7 && col[0] == '#') {
                unsigned long rgb = std::strtoul(col.c_str() + col.size() - 6, nullptr, 16);
                ChannelInfo &ci = info.channelInfo[size_t(c)];
                ci.color =
                    glm::vec3(float((rgb >> 16) & 255), float((rgb >> 8) & 255), float(rgb & 255)) /
                    255.0f;
                ci.hasColor = true;
            }
            ++c;
        }
    }

    // Step 7: allocate (bounded by what the file can hold) and decode every subblock.
    const glm::ivec3 size{int(extent[0]), int(extent[1]), int(extent[2])};
    uint64_t bound = compressions.size() == 1 && *compressions.begin() == 0
                         ? v.Size()
                         : MaxInflatedBytes(v.Size());
    // Mosaic gaps are not in the file: allow the canvas up to 4× the tiles it holds.
    AllocateDataset(path, size, channels, int(extent[4]), pf.type,
                    std::max<uint64_t>(bound, 0) * (chosen.size() > 1 ? 4 : 1), &dataset);
    const size_t sb = SampleBytes(pf.type), pixelBytes = sb * size_t(pf.samples);
    // The fast route (io/span_reader.h): one grey subblock per plane, stored raw and
    // covering the whole plane, is a span of its volume.
    std::vector<FileSpan> spans;
    bool direct = pf.samples == 1 && (pf.type == SampleType::U8 || pf.type == SampleType::U16 ||
                                      pf.type == SampleType::F32);
    const uint64_t planeBytes = uint64_t(size.x) * uint64_t(size.y) * sb;
    for (const DirectoryEntry *e : chosen) {
        if (!direct) break;
        const uint64_t s = uint64_t(e->filePosition), d = s + kSegmentHeader;
        const DimensionEntry *x = e->Dim('X'), *y = e->Dim('Y');
        if (SegmentId(v, s) != "ZISRAWSUBBLOCK" || x->start != lo[0] || y->start != lo[1] ||
            x->storedSize != size.x || y->storedSize != size.y) {
            direct = false;
            break;
        }
        const int32_t metaSize = v.I32(d, "subblock header");
        const int64_t dataSize = v.I64(d + 8, "subblock header");
        DirectoryEntry own;
        const uint64_t entrySize = ParseEntry(v, d + 16, &own);
        const bool raw = e->compression == 0 || ((e->compression == 5 || e->compression == 6) &&
                                                 uint64_t(dataSize) == planeBytes);
        if (metaSize < 0 || dataSize < 0 || !raw || uint64_t(dataSize) < planeBytes) {
            direct = false;
            break;
        }
        const uint64_t dataPos = d + std::max<uint64_t>(256, 16 + entrySize) + uint64_t(metaSize);
        v.Check(dataPos, planeBytes, "subblock data");
        const int z = int(e->Start('Z') - lo[2]), c = int(e->Start('C') - lo[3]),
                  t = int(e->Start('T') - lo[4]);
        spans.push_back({dataPos, planeBytes, size_t(t) * size_t(channels) + size_t(c),
                         uint64_t(z) * planeBytes});
    }
    direct = direct && SpansTile(spans, dataset);
    if (direct) ReadSpans(path, spans, &dataset);
    std::vector<uint8_t> pixels;
    for (const DirectoryEntry *e : chosen) {
        if (direct) break;
        uint64_t s = uint64_t(e->filePosition);
        if (SegmentId(v, s) != "ZISRAWSUBBLOCK")
            throw FileError(path, "no ZISRAWSUBBLOCK segment at offset " + std::to_string(s));
        uint64_t d = s + kSegmentHeader;
        int32_t metaSize = v.I32(d, "subblock header");
        int64_t dataSize = v.I64(d + 8, "subblock header");
        DirectoryEntry own;
        uint64_t entrySize = ParseEntry(v, d + 16, &own);
        if (metaSize < 0 || dataSize < 0) throw FileError(path, "negative subblock sizes");
        uint64_t dataPos = d + std::max<uint64_t>(256, 16 + entrySize) + uint64_t(metaSize);
        const uint8_t *data = v.Bytes(dataPos, uint64_t(dataSize), "subblock data");
        const DimensionEntry *x = e->Dim('X'), *y = e->Dim('Y');
        pixels.resize(size_t(x->storedSize) * size_t(y->storedSize) * pixelBytes);
        DecodeSubblock(path, *e, data, uint64_t(dataSize), pf.type, pf.samples, &pixels);
        int z = int(e->Start('Z') - lo[2]), c = int(e->Start('C') - lo[3]),
            t = int(e->Start('T') - lo[4]);
        int x0 = int(x->start - lo[0]), y0 = int(y->start - lo[1]);
        for (int k = 0; k < pf.samples; ++k) {
            // BGR order in the file; channels are R, G, B.
            int channel = c * pf.samples + (pf.samples == 3 ? 2 - k : k);
            Volume &vol = dataset.At(channel, t);
            for (int row = 0; row < y->storedSize; ++row)
                ConvertSamples(pixels.data() + size_t(row) * size_t(x->storedSize) * pixelBytes +
                                   size_t(k) * sb,
                               pf.type, false, size_t(x->storedSize), pixelBytes, &vol,
                               vol.Index(x0, y0 + row, z));
        }
    }

    // Step 8: what `info` shows.
    info.extra.emplace_back("czi version", std::to_string(major) + "." + std::to_string(minor));
    info.extra.emplace_back("pixel type", pf.name);
    std::string comp;
    for (int32_t c : compressions)
        comp += (comp.empty() ? "" : ", ") + std::string(CompressionName(c));
    info.extra.emplace_back("compression", comp);
    info.extra.emplace_back("scenes", std::to_string(scenes.size()));
    info.extra.emplace_back("scene", std::to_string(sceneIndex));
    info.extra.emplace_back("series", std::to_string(scenes.size()));
    int k = 0;
    for (int32_t sc : scenes) {
        info.extra.emplace_back("series " + std::to_string(k),
                                sceneNames[size_t(k)] + ": " + sceneShape(sc));
        ++k;
    }
    info.extra.emplace_back("subblocks", std::to_string(chosen.size()));
    FinishDataset(&dataset, options, !direct);
    return dataset;
}

}  // namespace fluoray
