#include "io/oib.h"

#include <algorithm>
#include <cstring>
#include <set>

#include "core/error.h"
#include "core/text.h"
#include "io/file_bytes.h"
#include "io/oif.h"
#include "io/tiff.h"

namespace fluoray {

namespace {
constexpr uint32_t kEndOfChain = 0xFFFFFFFE;
constexpr uint32_t kFreeSect = 0xFFFFFFFF;
constexpr uint32_t kMaxRegSect = 0xFFFFFFFA;
}  // namespace

CompoundFile::CompoundFile(std::string name, const uint8_t *data, size_t size)
    : name_(std::move(name)), data_(data), size_(size) {
    ByteView v(name_, data, size);
    // Step 1: the 512-byte header.
    static const uint8_t kSig[8] = {0xD0, 0xCF, 0x11, 0xE0, 0xA1, 0xB1, 0x1A, 0xE1};
    if (size < 512 || std::memcmp(data, kSig, 8) != 0)
        throw FileError(name_, "not an OLE2 compound file (bad signature)");
    uint16_t sectorShift = v.U16(0x1E, "header"), miniShift = v.U16(0x20, "header");
    if ((sectorShift != 9 && sectorShift != 12) || miniShift != 6)
        throw FileError(name_, "OLE2: bad sector sizes (shift " + std::to_string(sectorShift) +
                                   ", " + std::to_string(miniShift) + ")");
    sectorSize_ = 1u << sectorShift;
    miniSectorSize_ = 1u << miniShift;
    miniCutoff_ = v.U32(0x38, "header");
    const uint32_t numFat = v.U32(0x2C, "header"), firstDir = v.U32(0x30, "header"),
                   firstMiniFat = v.U32(0x3C, "header"), numMiniFat = v.U32(0x40, "header"),
                   firstDifat = v.U32(0x44, "header"), numDifat = v.U32(0x48, "header");
    const uint64_t sectors = (size_ + sectorSize_ - 1) / sectorSize_;
    if (numFat > sectors || numDifat > sectors || numMiniFat > sectors)
        throw FileError(
            name_, "OLE2: header counts exceed the file's " + std::to_string(sectors) + " sectors");

    // Step 2: the FAT's sectors, from the header's 109 DIFAT slots and the DIFAT chain.
    std::vector<uint32_t> fatSectors;
    for (uint32_t i = 0; i < 109 && fatSectors.size() < numFat; ++i) {
        uint32_t s = v.U32(0x4C + 4 * i, "header DIFAT");
        if (s <= kMaxRegSect) fatSectors.push_back(s);
    }
    uint32_t d = firstDifat;
    for (uint32_t k = 0; k < numDifat && d <= kMaxRegSect && fatSectors.size() < numFat; ++k) {
        uint64_t off = (uint64_t(d) + 1) * sectorSize_;
        uint32_t per = sectorSize_ / 4 - 1;
        for (uint32_t i = 0; i < per && fatSectors.size() < numFat; ++i) {
            uint32_t s = v.U32(off + 4 * i, "DIFAT sector");
            if (s <= kMaxRegSect) fatSectors.push_back(s);
        }
        d = v.U32(off + 4 * per, "DIFAT sector");
    }
    for (uint32_t s : fatSectors) {
        uint64_t off = (uint64_t(s) + 1) * sectorSize_;
        const uint8_t *p = v.Bytes(off, sectorSize_, "FAT sector");
        for (uint32_t i = 0; i < sectorSize_ / 4; ++i)
            fat_.push_back(uint32_t(p[4 * i]) | uint32_t(p[4 * i + 1]) << 8 |
                           uint32_t(p[4 * i + 2]) << 16 | uint32_t(p[4 * i + 3]) << 24);
    }

    // Step 3: the directory (128-byte entries) and the tree of names.
    std::vector<uint8_t> dir = ReadChain(fat_, firstDir, ~uint64_t(0), false, "directory");
    ByteView dv(name_, dir.data(), dir.size());
    const size_t count = dir.size() / 128;
    if (count == 0) throw FileError(name_, "OLE2: empty directory");
    struct Raw {
        std::string name;
        int type;
        uint32_t left, right, child, start;
        uint64_t size;
    };
    std::vector<Raw> raw(count);
    for (size_t i = 0; i < count; ++i) {
        uint64_t o = i * 128;
        uint16_t nameBytes = std::min<uint16_t>(dv.U16(o + 64, "directory entry"), 64);
        for (uint16_t k = 0; k + 1 < nameBytes; k += 2) {
            uint16_t c = dv.U16(o + k, "directory entry");
            if (c == 0) break;
            raw[i].name += c < 0x80 ? char(c) : '?';
        }
        raw[i].type = dv.U8(o + 66, "directory entry");
        raw[i].left = dv.U32(o + 68, "directory entry");
        raw[i].right = dv.U32(o + 72, "directory entry");
        raw[i].child = dv.U32(o + 76, "directory entry");
        raw[i].start = dv.U32(o + 116, "directory entry");
        raw[i].size = dv.U64(o + 120, "directory entry");
        if (sectorShift == 9) raw[i].size &= 0xFFFFFFFFu;  // version 3: high half unused
    }
    if (raw[0].type != 5) throw FileError(name_, "OLE2: first directory entry is not the root");
    // Walk the red-black trees (siblings left/right, storages' children) without
    // recursion; every entry is visited at most once, so cycles end.
    std::vector<bool> seen(count, false);
    std::vector<std::pair<uint32_t, std::string>> stack = {{raw[0].child, ""}};
    while (!stack.empty()) {
        auto [i, prefix] = stack.back();
        stack.pop_back();
        if (i >= count || seen[i]) continue;
        seen[i] = true;
        const Raw &e = raw[i];
        stack.push_back({e.left, prefix});
        stack.push_back({e.right, prefix});
        if (e.type == 1) stack.push_back({e.child, prefix + e.name + "/"});
        if (e.type == 2) entries_.push_back({prefix + e.name, 2, e.start, e.size});
    }

    // Step 4: the mini FAT and the mini stream (the root entry's data).
    if (numMiniFat > 0 && firstMiniFat <= kMaxRegSect) {
        std::vector<uint8_t> mf = ReadChain(fat_, firstMiniFat, ~uint64_t(0), false, "mini FAT");
        for (size_t i = 0; i + 4 <= mf.size(); i += 4)
            miniFat_.push_back(uint32_t(mf[i]) | uint32_t(mf[i + 1]) << 8 |
                               uint32_t(mf[i + 2]) << 16 | uint32_t(mf[i + 3]) << 24);
    }
    if (raw[0].start <= kMaxRegSect && raw[0].size > 0)
        miniStream_ = ReadChain(fat_, raw[0].start, raw[0].size, false, "mini stream");
}

std::vector<uint32_t> CompoundFile::Chain(const std::vector<uint32_t> &fat, uint32_t start,
                                          const char *what) const {
    std::vector<uint32_t> chain;
    for (uint32_t s = start; s != kEndOfChain;) {
        if (s >= fat.size())
            throw FileError(name_, std::string("OLE2: ") + what + " chain points at sector " +
                                       std::to_string(s) + " outside the allocation table");
        if (chain.size() >= fat.size())
            throw FileError(name_, std::string("OLE2: ") + what + " chain loops");
        chain.push_back(s);
        s = fat[s];
        if (s == kFreeSect)
            throw FileError(name_, std::string("OLE2: ") + what + " chain hits a free sector");
    }
    return chain;
}

std::vector<uint8_t> CompoundFile::ReadChain(const std::vector<uint32_t> &fat, uint32_t start,
                                             uint64_t size, bool mini, const char *what) const {
    std::vector<uint32_t> chain = Chain(fat, start, what);
    const uint64_t unit = mini ? miniSectorSize_ : sectorSize_;
    uint64_t have = uint64_t(chain.size()) * unit;
    if (size == ~uint64_t(0)) size = have;
    if (size > have)
        throw FileError(name_, std::string("truncated: OLE2 ") + what + " of " +
                                   std::to_string(size) + " bytes has only " +
                                   std::to_string(chain.size()) + " sectors");
    std::vector<uint8_t> out;
    out.reserve(size_t(size));
    for (uint32_t s : chain) {
        if (out.size() >= size) break;
        size_t n = size_t(std::min<uint64_t>(unit, size - out.size()));
        if (mini) {
            uint64_t off = uint64_t(s) * unit;
            if (off + n > miniStream_.size())
                throw FileError(name_,
                                std::string("truncated: OLE2 ") + what + " past the mini stream");
            out.insert(out.end(), miniStream_.begin() + long(off),
                       miniStream_.begin() + long(off + n));
        } else {
            uint64_t off = (uint64_t(s) + 1) * unit;
            ByteView v(name_, data_, size_);
            const uint8_t *p = v.Bytes(off, n, what);
            out.insert(out.end(), p, p + n);
        }
    }
    return out;
}

std::vector<std::string> CompoundFile::Streams() const {
    std::vector<std::string> out;
    for (const Entry &e : entries_) out.push_back(e.path);
    return out;
}

bool CompoundFile::Has(const std::string &path) const {
    for (const Entry &e : entries_)
        if (e.path == path) return true;
    return false;
}

std::vector<uint8_t> CompoundFile::Read(const std::string &path) const {
    for (const Entry &e : entries_)
        if (e.path == path) {
            bool mini = e.size < miniCutoff_;
            return ReadChain(mini ? miniFat_ : fat_, e.start, e.size, mini, path.c_str());
        }
    throw FileError(name_, "OLE2: no stream \"" + path + "\"");
}

Dataset ReadOib(const std::string &path, const ReadOptions &options) {
    MappedFile file(path);
    CompoundFile cf(path, file.Data(), file.Size());
    // OibInfo.txt maps stream names to the OIF file names they hold.
    if (!cf.Has("OibInfo.txt")) throw FileError(path, "OIB: no OibInfo.txt stream");
    IniSections info = ParseOlympusIni(cf.Read("OibInfo.txt"));
    const auto &save = info["OibSaveInfo"];
    std::map<std::string, std::string> byBase;  // "Stream00001" → "Storage00001/Stream00001"
    for (const std::string &s : cf.Streams()) byBase[BaseName(s)] = s;
    std::map<std::string, std::string> fileToStream;  // "s_C001.tif" → compound path
    for (const auto &[k, val] : save)
        if (k.rfind("Stream", 0) == 0 && byBase.count(k)) fileToStream[BaseName(val)] = byBase[k];
    auto main = save.find("MainFileName");
    if (main == save.end() || !byBase.count(main->second))
        throw FileError(path, "OIB: OibInfo.txt names no main settings stream");
    IniSections ini = ParseOlympusIni(cf.Read(byBase[main->second]));
    std::vector<std::string> names;
    for (const auto &[name, stream] : fileToStream) names.push_back(name);
    auto open = [&](const std::string &name) {
        auto t = std::make_unique<OifTiff>();
        t->bytes = cf.Read(fileToStream.at(name));
        t->file = std::make_unique<TiffFile>(path + ":" + name, t->bytes.data(), t->bytes.size());
        return t;
    };
    Dataset d = ReadOifContent(path, "oib", ini, names, open, options);
    d.info.extra.emplace_back("oib streams", std::to_string(cf.Streams().size()));
    return d;
}

}  // namespace fluoray
