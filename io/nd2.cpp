#include "io/nd2.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/error.h"
#include "io/decompress.h"
#include "io/file_bytes.h"
#include "io/samples.h"

namespace fluoray {

const Nd2Node *Nd2Node::Child(const std::string &childName) const {
    for (const Nd2Node &c : children)
        if (c.name == childName) return &c;
    return nullptr;
}

double Nd2Node::Number(const std::string &childName, double fallback) const {
    const Nd2Node *c = Child(childName);
    return c && c->type >= 1 && c->type <= 6 ? c->number : fallback;
}

namespace {

constexpr uint32_t kChunkMagic = 0x0ABECEDA;
constexpr uint32_t kJp2Magic = 0x0C000000;
constexpr int kMaxDepth = 32;
// Loop products saturate here: far beyond any sequence count a file can hold.
constexpr int64_t kCountCap = int64_t(1) << 40;

// Metadata numbers as integers. The LV values are doubles of any size (a corrupt file's
// are NaN or 1e300), and converting those is undefined: values outside ±2^53 (or, for
// Int, outside int) become -1, which the checks on every size refuse.
int64_t Whole(double v) {
    return v >= -9007199254740992.0 && v <= 9007199254740992.0 ? int64_t(v) : -1;
}
int Int(double v) {
    return v >= -2147483648.0 && v <= 2147483647.0 ? int(v) : -1;
}

// a·b for counts a, b ≥ 0, saturating at kCountCap.
int64_t Times(int64_t a, int64_t b) {
    if (a <= 0 || b <= 0) return 0;
    return a > kCountCap / b ? kCountCap : std::min(a * b, kCountCap);
}

// UTF-16LE (NUL-terminated or not) → UTF-8.
std::string Utf16ToUtf8(const uint8_t *p, size_t units) {
    std::string out;
    for (size_t i = 0; i < units; ++i) {
        uint32_t c = uint32_t(p[2 * i]) | uint32_t(p[2 * i + 1]) << 8;
        if (c == 0) break;
        if (c >= 0xD800 && c < 0xDC00 && i + 1 < units) {
            uint32_t d = uint32_t(p[2 * i + 2]) | uint32_t(p[2 * i + 3]) << 8;
            if (d >= 0xDC00 && d < 0xE000) c = 0x10000 + ((c - 0xD800) << 10) + (d - 0xDC00), ++i;
        }
        if (c < 0x80)
            out += char(c);
        else if (c < 0x800)
            out += char(0xC0 | (c >> 6)), out += char(0x80 | (c & 63));
        else if (c < 0x10000)
            out += char(0xE0 | (c >> 12)), out += char(0x80 | ((c >> 6) & 63)),
                out += char(0x80 | (c & 63));
        else
            out += char(0xF0 | (c >> 18)), out += char(0x80 | ((c >> 12) & 63)),
                out += char(0x80 | ((c >> 6) & 63)), out += char(0x80 | (c & 63));
    }
    return out;
}

struct LvParser {
    const ByteView &v;
    size_t nodes = 0;

    // Parses up to `count` items (all when count < 0) from [pos, end).
    void Items(uint64_t pos, uint64_t end, int64_t count, int depth, Nd2Node *parent) {
        if (depth > kMaxDepth) throw FileError(v.Name(), "LV metadata nested too deeply");
        for (int64_t i = 0; (count < 0 || i < count) && pos < end; ++i) {
            if (++nodes > 1000000) throw FileError(v.Name(), "LV metadata has too many items");
            uint64_t start = pos;
            uint8_t type = v.U8(pos, "LV item");
            if (type == 76) {  // 'L': a zlib-compressed LV block after 10 bytes
                v.Check(pos + 1, 10, "compressed LV header");
                throw FileError(v.Name(), "compressed LV metadata not supported");
            }
            uint8_t nameLen = v.U8(pos + 1, "LV item");
            const uint8_t *np = v.Bytes(pos + 2, uint64_t(nameLen) * 2, "LV item name");
            Nd2Node node;
            node.type = type;
            node.name = Utf16ToUtf8(np, nameLen);
            pos += 2 + uint64_t(nameLen) * 2;
            switch (type) {
                case 1:
                    node.number = v.U8(pos, "LV bool"), pos += 1;
                    break;
                case 2:
                    node.number = double(v.I32(pos, "LV int32")), pos += 4;
                    break;
                case 3:
                    node.number = double(v.U32(pos, "LV uint32")), pos += 4;
                    break;
                case 4:
                    node.number = double(v.I64(pos, "LV int64")), pos += 8;
                    break;
                case 5:
                case 7:
                    node.number = double(v.U64(pos, "LV uint64")), pos += 8;
                    break;
                case 6:
                    node.number = v.F64(pos, "LV double"), pos += 8;
                    break;
                case 8: {
                    uint64_t q = pos;
                    while (true) {
                        v.Check(q, 2, "LV string");
                        if (v.Data()[q] == 0 && v.Data()[q + 1] == 0) break;
                        q += 2;
                    }
                    node.text = Utf16ToUtf8(v.Data() + pos, size_t(q - pos) / 2);
                    pos = q + 2;
                    break;
                }
                case 9: {
                    uint64_t n = v.U64(pos, "LV byte array");
                    v.Check(pos + 8, n, "LV byte array");
                    pos += 8 + n;
                    break;
                }
                case 11: {
                    uint32_t itemCount = v.U32(pos, "LV level");
                    uint64_t length = v.U64(pos + 4, "LV level");
                    pos += 12;
                    // `length` runs from the item's start to the end of its children; an
                    // offset table of itemCount u64 follows.
                    if (length < pos - start || length > v.Size() - start)
                        throw FileError(v.Name(), "LV level \"" + node.name + "\" has bad length " +
                                                      std::to_string(length));
                    uint64_t childEnd = start + length;
                    Items(pos, childEnd, itemCount, depth + 1, &node);
                    pos = childEnd + uint64_t(itemCount) * 8;
                    break;
                }
                default:
                    throw FileError(v.Name(), "LV item of unknown type " + std::to_string(type) +
                                                  " at offset " + std::to_string(start));
            }
            parent->children.push_back(std::move(node));
        }
    }
};

struct Chunk {
    uint64_t offset = 0, size = 0;
};

// The data of the chunk whose header is at `offset`.
ByteView ChunkData(const ByteView &v, uint64_t offset, const std::string &what) {
    if (v.U32(offset, "chunk header") != kChunkMagic)
        throw FileError(v.Name(),
                        "no chunk magic at offset " + std::to_string(offset) + " (" + what + ")");
    uint32_t nameLen = v.U32(offset + 4, "chunk header");
    uint64_t dataLen = v.U64(offset + 8, "chunk header");
    return v.Sub(offset + 16 + nameLen, dataLen, ("chunk " + what).c_str());
}

const Nd2Node *Find(const Nd2Node *n, std::initializer_list<const char *> path) {
    for (const char *p : path) {
        if (!n) return nullptr;
        n = n->Child(p);
    }
    return n;
}

// The experiment loops, outermost first: (type, count, z step).
struct Loop {
    int type;
    int64_t count;
    double zStep = 0.0;
};

void CollectLoops(const Nd2Node *exp, int depth, std::vector<Loop> *loops) {
    if (!exp || depth > kMaxDepth) return;
    if (const Nd2Node *inner = exp->Child("SLxExperiment")) exp = inner;
    int type = Int(exp->Number("eType"));
    const Nd2Node *pars = exp->Child("uLoopPars");
    if (pars && pars->children.size() == 1 && pars->children[0].name.empty() &&
        pars->children[0].type == 11)
        pars = &pars->children[0];
    if (pars) {
        int64_t count = Whole(pars->Number("uiCount"));
        if (type == 8 && count == 0)
            if (const Nd2Node *periods = pars->Child("pPeriod"))
                for (const Nd2Node &p : periods->children)  // each term within ±2^53
                    count = std::min(count + Whole(p.Number("uiCount")), kCountCap);
        Loop loop{type, count};
        if (type == 4) {
            loop.zStep = std::fabs(pars->Number("dZStep"));
            if (loop.zStep == 0.0 && count > 1)
                loop.zStep =
                    std::fabs(pars->Number("dZHigh") - pars->Number("dZLow")) / double(count - 1);
        }
        if (count > 0 && type != 6 && type != 7) loops->push_back(loop);
    }
    if (const Nd2Node *next = exp->Child("ppNextLevelEx"))
        for (const Nd2Node &item : next->children) CollectLoops(&item, depth + 1, loops);
}

}  // namespace

Nd2Node ParseNd2Lv(const std::string &name, const uint8_t *data, size_t size) {
    ByteView v(name, data, size);
    LvParser p{v};
    Nd2Node root;
    p.Items(0, size, -1, 0, &root);
    return root;
}

Dataset ReadNd2(const std::string &path, const ReadOptions &options) {
    MappedFile file(path);
    ByteView v(path, file.Data(), file.Size());

    // Step 1: the signature chunk at the start, the chunk map at the end.
    if (v.Size() < 112) throw FileError(path, "not an ND2 file (too short)");
    uint32_t magic = v.U32(0, "file header");
    if (magic == kJp2Magic) throw FileError(path, "ND2 version 1 (JPEG 2000) not supported");
    if (magic != kChunkMagic ||
        v.String(16, 32, "file header") != "ND2 FILE SIGNATURE CHUNK NAME01!")
        throw FileError(path, "not an ND2 file (bad signature chunk)");
    std::string version = v.String(48, 6, "file header");
    std::string sig = v.String(v.Size() - 40, 32, "chunk map signature");
    if (sig != "ND2 CHUNK MAP SIGNATURE 0000001!")
        throw FileError(path, "no chunk map signature at the end of the file (truncated?)");
    ByteView mapData = ChunkData(v, v.U64(v.Size() - 8, "chunk map offset"), "chunk map");
    std::map<std::string, Chunk> chunks;
    for (uint64_t p = 0; p < mapData.Size();) {
        const void *bang = std::memchr(mapData.Data() + p, '!', size_t(mapData.Size() - p));
        if (!bang) throw FileError(path, "chunk map entry without '!'");
        uint64_t e = uint64_t(static_cast<const uint8_t *>(bang) - mapData.Data()) + 1;
        std::string name = mapData.String(p, e - p, "chunk map");
        if (name == "ND2 CHUNK MAP SIGNATURE 0000001!") break;
        chunks[name] = {mapData.U64(e, "chunk map entry"), mapData.U64(e + 8, "chunk map entry")};
        p = e + 16;
    }
    auto lv = [&](const std::string &name) -> Nd2Node {
        auto it = chunks.find(name);
        if (it == chunks.end()) return {};
        ByteView d = ChunkData(v, it->second.offset, name);
        return ParseNd2Lv(path, d.Data(), d.Size());
    };
    if (!chunks.count("ImageAttributesLV!")) {
        if (chunks.count("ImageAttributes!"))
            throw FileError(path, "ND2 " + version + " with XML metadata not supported");
        throw FileError(path, "no ImageAttributesLV chunk");
    }

    // Step 2: the image attributes.
    Nd2Node attrRoot = lv("ImageAttributesLV!");
    const Nd2Node *attr = attrRoot.Child("SLxImageAttributes");
    if (!attr) throw FileError(path, "ImageAttributesLV lacks SLxImageAttributes");
    const int64_t width = Whole(attr->Number("uiWidth")), height = Whole(attr->Number("uiHeight"));
    const int64_t comps = Whole(attr->Number("uiComp", 1));
    const int bpc = Int(attr->Number("uiBpcInMemory"));
    const int significant = Int(attr->Number("uiBpcSignificant"));
    const int64_t sequences = Whole(attr->Number("uiSequenceCount"));
    int64_t widthBytes = Whole(attr->Number("uiWidthBytes"));
    const int compression = Int(attr->Number("eCompression", 2));
    if (width <= 0 || height <= 0 || width > (1 << 30) || height > (1 << 30) || comps <= 0 ||
        comps > 1024 || sequences <= 0)
        throw FileError(path, "bad image attributes " + std::to_string(width) + "x" +
                                  std::to_string(height) + ", " + std::to_string(comps) +
                                  " components, " + std::to_string(sequences) + " frames");
    SampleType type;
    if (bpc == 8)
        type = SampleType::U8;
    else if (bpc == 16)
        type = SampleType::U16;
    else if (bpc == 32)
        type = SampleType::F32;
    else
        throw FileError(path, std::to_string(bpc) + " bits per component not supported");
    const uint64_t pixelBytes = uint64_t(comps) * SampleBytes(type);
    if (widthBytes == 0) widthBytes = int64_t(uint64_t(width) * pixelBytes);
    if (widthBytes < int64_t(uint64_t(width) * pixelBytes))
        throw FileError(path, "row of " + std::to_string(widthBytes) + " bytes is too short");

    // Step 3: loops → frames (T) and planes (Z); XY positions beyond the first skipped.
    Nd2Node expRoot = lv("ImageMetadataLV!");
    std::vector<Loop> loops;
    CollectLoops(expRoot.Child("SLxExperiment"), 0, &loops);
    int64_t product = 1;
    for (const Loop &l : loops) product = Times(product, l.count);
    if (loops.empty() || product != sequences) {
        // No loops, or an acquisition stopped early: keep what the inner loops explain.
        if (loops.empty()) loops.push_back({4, sequences});
        int64_t inner = 1;
        for (size_t i = 1; i < loops.size(); ++i) inner = Times(inner, loops[i].count);
        loops[0].count = std::max<int64_t>(1, sequences / std::max<int64_t>(inner, 1));
    }
    int64_t zCount = 1, tCount = 1, pCount = 1;
    double zStep = 0.0;
    for (const Loop &l : loops) {
        if (l.type == 4)
            zCount = Times(zCount, l.count), zStep = l.zStep;
        else if (l.type == 2)
            pCount = Times(pCount, l.count);
        else
            tCount = Times(tCount, l.count);
    }
    if (zCount > (1 << 30) || tCount > (1 << 30))
        throw FileError(path, "the experiment loops give " + std::to_string(zCount) +
                                  " planes and " + std::to_string(tCount) + " time points");

    // Step 4: calibration and channels.
    Dataset dataset;
    DatasetInfo &info = dataset.info;
    info.path = path;
    info.format = "nd2";
    Nd2Node seqRoot = lv("ImageMetadataSeqLV|0!");
    const Nd2Node *pic = seqRoot.Child("SLxPictureMetadata");
    if (pic) {
        double cal = pic->Number("dCalibration");
        if (std::isfinite(cal) && cal > 0.0 && pic->Number("bCalibrated", 1) != 0) {
            info.spacing.x = info.spacing.y = cal;
            info.spacingFromFile = true;
        }
    }
    if (zStep > 0.0 && std::isfinite(zStep)) info.spacing.z = zStep;
    if (significant > 0 && significant < bpc && type == SampleType::U16)
        info.bitsUsed = significant;

    // Step 5: allocate and read each frame.
    AllocateDataset(
        path, glm::ivec3(int(width), int(height), int(zCount)), int(comps), int(tCount), type,
        uint64_t(sequences) * uint64_t(height) * uint64_t(widthBytes) <= MaxInflatedBytes(v.Size())
            ? MaxInflatedBytes(v.Size())
            : v.Size(),
        &dataset);
    const uint64_t frameBytes = uint64_t(height) * uint64_t(widthBytes);
    std::vector<uint8_t> inflated;
    int64_t missing = 0;
    for (int64_t t = 0; t < tCount; ++t)
        for (int64_t z = 0; z < zCount; ++z) {
            // Sequence index: row-major over the loops, outermost first, position 0.
            int64_t seq = 0;
            int64_t tLeft = t, zLeft = z;
            std::vector<int64_t> idx(loops.size(), 0);
            for (size_t i = loops.size(); i-- > 0;) {
                if (loops[i].type == 4)
                    idx[i] = zLeft % loops[i].count, zLeft /= loops[i].count;
                else if (loops[i].type != 2)
                    idx[i] = tLeft % loops[i].count, tLeft /= loops[i].count;
            }
            for (size_t i = 0; i < loops.size(); ++i) seq = seq * loops[i].count + idx[i];
            auto it = chunks.find("ImageDataSeq|" + std::to_string(seq) + "!");
            if (it == chunks.end()) {
                ++missing;
                continue;
            }
            ByteView d = ChunkData(v, it->second.offset, it->first);
            const uint8_t *pixels;
            if (compression == 0) {
                ByteView packed = d.Sub(8, d.Size() < 8 ? 0 : d.Size() - 8, "compressed frame");
                inflated.resize(size_t(frameBytes));
                InflateExact(path, packed.Data(), packed.Size(), inflated.data(), inflated.size());
                pixels = inflated.data();
            } else {
                pixels = d.Bytes(8, frameBytes, "frame pixels");
            }
            for (int64_t c = 0; c < comps; ++c) {
                Volume &vol = dataset.At(int(c), int(t));
                for (int64_t y = 0; y < height; ++y)
                    ConvertSamples(pixels + uint64_t(y) * uint64_t(widthBytes) +
                                       uint64_t(c) * SampleBytes(type),
                                   type, false, size_t(width), size_t(pixelBytes), &vol,
                                   vol.Index(0, int(y), int(z)));
            }
        }
    if (missing == tCount * zCount) throw FileError(path, "no ImageDataSeq frames");

    // Step 6: channel names and colours from the picture planes.
    info.channelInfo.resize(size_t(comps));
    if (const Nd2Node *planes = Find(pic, {"sPicturePlanes", "sPlaneNew"})) {
        size_t c = 0;
        for (const Nd2Node &plane : planes->children) {
            if (c >= info.channelInfo.size()) break;
            ChannelInfo &ci = info.channelInfo[c++];
            if (const Nd2Node *d = plane.Child("sDescription")) ci.name = d->text;
            if (const Nd2Node *col = plane.Child("uiColor")) {
                uint32_t abgr = uint32_t(col->number);
                ci.color = glm::vec3(float(abgr & 255), float((abgr >> 8) & 255),
                                     float((abgr >> 16) & 255)) /
                           255.0f;
                ci.hasColor = true;
            }
            // Wavelengths: the fluorescent probe's spectra, else the first filter's
            // (whose excitation points, when several, are one per channel).
            auto spectrumMax = [](const Nd2Node *spectrum) {
                double m = 0.0;
                if (const Nd2Node *pts = spectrum ? spectrum->Child("pPoint") : nullptr)
                    for (const Nd2Node &pt : pts->children)
                        m = std::max(m, pt.Number("dWavelength"));
                return m;
            };
            const Nd2Node *probe = plane.Child("pFluorescentProbe");
            const Nd2Node *filters = Find(&plane, {"pFilterPath", "m_pFilter"});
            const Nd2Node *filter =
                filters && !filters->children.empty() ? &filters->children[0] : nullptr;
            ci.excitationNm = probe ? spectrumMax(probe->Child("m_ExcitationSpectrum")) : 0.0;
            ci.emissionNm = probe ? spectrumMax(probe->Child("m_EmissionSpectrum")) : 0.0;
            if (ci.excitationNm == 0.0 && filter) {
                const Nd2Node *ex = filter->Child("m_ExcitationSpectrum");
                const Nd2Node *pts = ex ? ex->Child("pPoint") : nullptr;
                bool perChannel = pts && pts->children.size() > 1;
                for (const Nd2Node &pt : pts ? pts->children : std::vector<Nd2Node>())
                    perChannel = perChannel && pt.Number("eType") == 4;
                if (perChannel && c - 1 < pts->children.size())
                    ci.excitationNm = pts->children[c - 1].Number("dWavelength");
                if (ci.excitationNm == 0.0) ci.excitationNm = spectrumMax(ex);
            }
            if (ci.emissionNm == 0.0 && filter)
                ci.emissionNm = spectrumMax(filter->Child("m_EmissionSpectrum"));
        }
    }

    // Step 7: what `info` shows.
    info.extra.emplace_back("nd2 version", version);
    info.extra.emplace_back("sequence count", std::to_string(sequences));
    info.extra.emplace_back("bits significant", std::to_string(significant));
    info.extra.emplace_back("compression", compression == 0   ? "lossless (zlib)"
                                           : compression == 1 ? "lossy"
                                                              : "none");
    if (pCount > 1)
        info.extra.emplace_back("xy positions", std::to_string(pCount) + " (position 0 read)");
    if (missing) info.extra.emplace_back("missing frames", std::to_string(missing));
    FinishDataset(&dataset, options);
    return dataset;
}

}  // namespace fluoray
