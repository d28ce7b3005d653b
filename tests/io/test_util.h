// Helpers for the io tests: a temporary folder, a libtiff writer for synthetic stacks and
// a byte-level TIFF builder for files libtiff would refuse to write (absurd headers,
// private tags, ImageJ's contiguous layout).
#pragma once

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <tiffio.h>

namespace fluoray::test {

// A fresh folder under the system temp folder, removed with everything in it.
class TempDir {
  public:
    TempDir() {
        std::string pattern = (std::filesystem::temp_directory_path() / "fluoray-io-XXXXXX");
        std::vector<char> buf(pattern.begin(), pattern.end());
        buf.push_back('\0');
        if (!mkdtemp(buf.data())) throw std::runtime_error("mkdtemp failed");
        path_ = buf.data();
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path_, ec);
    }
    std::string Path(const std::string &name) const { return (path_ / name).string(); }
    const std::filesystem::path &Root() const { return path_; }

  private:
    std::filesystem::path path_;
};

inline std::vector<uint8_t> ReadFileBytes(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), {});
}

inline void WriteFileBytes(const std::string &path, const std::vector<uint8_t> &bytes) {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char *>(bytes.data()), std::streamsize(bytes.size()));
}

// One page for WriteTiff. `data` holds width·height·spp samples of bits/8 bytes each,
// interleaved, host byte order, rows top to bottom.
struct PageSpec {
    int width = 0, height = 0;
    int spp = 1;
    int bits = 8;
    int sampleFormat = SAMPLEFORMAT_UINT;
    int photometric = PHOTOMETRIC_MINISBLACK;
    int planar = PLANARCONFIG_CONTIG;
    int compression = COMPRESSION_NONE;
    int rowsPerStrip = 0;  // 0: one strip
    int tile = 0;          // > 0: square tiles of this size (a multiple of 16)
    int subfileType = 0;
    std::string description;
    float xResolution = 0, yResolution = 0;  // 0: tags not written
    int resolutionUnit = RESUNIT_NONE;
    std::vector<uint8_t> data;
};

// Writes pages with libtiff; throws std::runtime_error when libtiff fails.
inline void WriteTiff(const std::string &path, const std::vector<PageSpec> &pages,
                      bool bigTiff = false) {
    TIFF *tif = TIFFOpen(path.c_str(), bigTiff ? "w8" : "w");
    if (!tif) throw std::runtime_error("cannot create " + path);
    for (const PageSpec &p : pages) {
        const size_t sb = size_t(p.bits / 8), spp = size_t(p.spp);
        const size_t w = size_t(p.width), h = size_t(p.height);
        if (p.data.size() != w * h * spp * sb) throw std::runtime_error("PageSpec data size");
        TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, uint32_t(p.width));
        TIFFSetField(tif, TIFFTAG_IMAGELENGTH, uint32_t(p.height));
        TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, uint16_t(p.bits));
        TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, uint16_t(p.spp));
        TIFFSetField(tif, TIFFTAG_SAMPLEFORMAT, uint16_t(p.sampleFormat));
        TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, uint16_t(p.photometric));
        TIFFSetField(tif, TIFFTAG_PLANARCONFIG, uint16_t(p.planar));
        TIFFSetField(tif, TIFFTAG_COMPRESSION, uint16_t(p.compression));
        if (p.subfileType) TIFFSetField(tif, TIFFTAG_SUBFILETYPE, uint32_t(p.subfileType));
        if (!p.description.empty())
            TIFFSetField(tif, TIFFTAG_IMAGEDESCRIPTION, p.description.c_str());
        if (p.xResolution > 0) {
            TIFFSetField(tif, TIFFTAG_XRESOLUTION, p.xResolution);
            TIFFSetField(tif, TIFFTAG_YRESOLUTION, p.yResolution);
            TIFFSetField(tif, TIFFTAG_RESOLUTIONUNIT, uint16_t(p.resolutionUnit));
        }
        std::vector<uint16_t> cmap;
        if (p.photometric == PHOTOMETRIC_PALETTE) {
            size_t n = size_t(1) << p.bits;
            cmap.resize(3 * n);
            for (size_t i = 0; i < n; ++i)  // a LUT that is not the identity
                cmap[i] = uint16_t(65535 - i * 257), cmap[n + i] = uint16_t(i * 100),
                cmap[2 * n + i] = 7;
            TIFFSetField(tif, TIFFTAG_COLORMAP, cmap.data(), cmap.data() + n, cmap.data() + 2 * n);
        }
        const bool separate = p.planar == PLANARCONFIG_SEPARATE;
        const size_t planes = separate ? spp : 1, cps = separate ? 1 : spp;
        // Chunk pixels of one plane: samples `plane` (separate) or all (contiguous).
        auto sample = [&](size_t x, size_t y, size_t plane, uint8_t *dst) {
            for (size_t s = 0; s < cps; ++s)
                std::memcpy(dst + s * sb, &p.data[((y * w + x) * spp + plane + s) * sb], sb);
        };
        if (p.tile > 0) {
            TIFFSetField(tif, TIFFTAG_TILEWIDTH, uint32_t(p.tile));
            TIFFSetField(tif, TIFFTAG_TILELENGTH, uint32_t(p.tile));
            const size_t t = size_t(p.tile);
            std::vector<uint8_t> buf(t * t * cps * sb);
            for (size_t plane = 0; plane < planes; ++plane)
                for (size_t y0 = 0; y0 < h; y0 += t)
                    for (size_t x0 = 0; x0 < w; x0 += t) {
                        std::fill(buf.begin(), buf.end(), 0xAB);  // padding, never read
                        for (size_t y = y0; y < std::min(h, y0 + t); ++y)
                            for (size_t x = x0; x < std::min(w, x0 + t); ++x)
                                sample(x, y, plane, &buf[((y - y0) * t + (x - x0)) * cps * sb]);
                        uint32_t index =
                            TIFFComputeTile(tif, uint32_t(x0), uint32_t(y0), 0, uint16_t(plane));
                        if (TIFFWriteEncodedTile(tif, index, buf.data(), tmsize_t(buf.size())) < 0)
                            throw std::runtime_error("TIFFWriteEncodedTile failed");
                    }
        } else {
            const size_t rps = p.rowsPerStrip > 0 ? size_t(p.rowsPerStrip) : h;
            TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, uint32_t(rps));
            const size_t strips = (h + rps - 1) / rps;
            for (size_t plane = 0; plane < planes; ++plane)
                for (size_t s = 0; s < strips; ++s) {
                    size_t y0 = s * rps, rows = std::min(rps, h - y0);
                    std::vector<uint8_t> buf(rows * w * cps * sb);
                    for (size_t y = 0; y < rows; ++y)
                        for (size_t x = 0; x < w; ++x)
                            sample(x, y0 + y, plane, &buf[(y * w + x) * cps * sb]);
                    if (TIFFWriteEncodedStrip(tif, uint32_t(plane * strips + s), buf.data(),
                                              tmsize_t(buf.size())) < 0)
                        throw std::runtime_error("TIFFWriteEncodedStrip failed");
                }
        }
        if (!TIFFWriteDirectory(tif)) throw std::runtime_error("TIFFWriteDirectory failed");
    }
    TIFFClose(tif);
}

// A byte-level little-endian classic TIFF with one IFD per `pages` entry, for headers
// libtiff would not write. Values of kDataOffset are replaced by the offset of `data`,
// which is appended after all IFDs.
struct RawEntry {
    uint16_t tag = 0;
    uint16_t type = 4;             // 1 BYTE, 2 ASCII, 3 SHORT, 4 LONG, 5 RATIONAL
    std::vector<uint32_t> values;  // RATIONAL: numerator, denominator pairs
    std::string text;              // ASCII (a NUL is appended)
    std::vector<uint8_t> bytes;    // BYTE
};
constexpr uint32_t kDataOffset = 0xDA7A0FF5u;

inline std::vector<uint8_t> BuildRawTiff(const std::vector<std::vector<RawEntry>> &pages,
                                         const std::vector<uint8_t> &data,
                                         bool loopToFirst = false) {
    std::vector<uint8_t> out = {'I', 'I', 42, 0, 8, 0, 0, 0};
    auto put16 = [](std::vector<uint8_t> &v, size_t at, uint32_t x) {
        v[at] = uint8_t(x), v[at + 1] = uint8_t(x >> 8);
    };
    auto put32 = [](std::vector<uint8_t> &v, size_t at, uint32_t x) {
        for (int i = 0; i < 4; ++i) v[at + size_t(i)] = uint8_t(x >> (8 * i));
    };
    // Pass 1: lay out IFDs and their out-of-line values to know where data goes.
    size_t ifdBytes = 0;
    for (const auto &entries : pages) {
        ifdBytes += 2 + 12 * entries.size() + 4;
        for (const RawEntry &e : entries) {
            size_t n = e.type == 2   ? e.text.size() + 1
                       : e.type == 1 ? e.bytes.size()
                                     : e.values.size() * (e.type == 3 ? 2 : 4);
            if (n > 4) ifdBytes += (n + 1) & ~size_t(1);
        }
    }
    const uint32_t dataOffset = uint32_t(8 + ifdBytes);
    // Pass 2: write.
    for (size_t pi = 0; pi < pages.size(); ++pi) {
        const auto &entries = pages[pi];
        size_t ifd = out.size();
        size_t extra = ifd + 2 + 12 * entries.size() + 4;
        out.resize(extra);
        put16(out, ifd, uint32_t(entries.size()));
        for (size_t i = 0; i < entries.size(); ++i) {
            const RawEntry &e = entries[i];
            std::vector<uint8_t> value;
            uint32_t count;
            if (e.type == 2) {
                value.assign(e.text.begin(), e.text.end());
                value.push_back(0);
                count = uint32_t(value.size());
            } else if (e.type == 1) {
                value = e.bytes;
                count = uint32_t(value.size());
            } else {
                size_t es = e.type == 3 ? 2 : 4;
                value.resize(e.values.size() * es);
                for (size_t k = 0; k < e.values.size(); ++k) {
                    uint32_t v = e.values[k] == kDataOffset ? dataOffset : e.values[k];
                    es == 2 ? put16(value, k * 2, v) : put32(value, k * 4, v);
                }
                count = uint32_t(e.type == 5 ? e.values.size() / 2 : e.values.size());
            }
            size_t at = ifd + 2 + 12 * i;
            put16(out, at, e.tag);
            put16(out, at + 2, e.type);
            put32(out, at + 4, count);
            if (value.size() <= 4) {
                std::memcpy(&out[at + 8], value.data(), value.size());
            } else {
                size_t off = out.size();
                out.insert(out.end(), value.begin(), value.end());
                if (out.size() & 1) out.push_back(0);
                put32(out, at + 8, uint32_t(off));
            }
        }
        bool last = pi + 1 == pages.size();
        put32(out, ifd + 2 + 12 * entries.size(),
              last ? (loopToFirst ? 8u : 0u) : uint32_t(out.size()));
    }
    if (out.size() != dataOffset) throw std::runtime_error("BuildRawTiff layout");
    out.insert(out.end(), data.begin(), data.end());
    return out;
}

// The entries of a minimal uncompressed single-strip grey page.
inline std::vector<RawEntry> RawGreyPage(uint32_t width, uint32_t height, uint32_t bits,
                                         uint32_t stripOffset, uint32_t stripBytes,
                                         const std::string &description = "") {
    std::vector<RawEntry> e = {
        {256, 4, {width}, "", {}}, {257, 4, {height}, "", {}}, {258, 3, {bits}, "", {}},
        {259, 3, {1}, "", {}},     {262, 3, {1}, "", {}},
    };
    if (!description.empty()) e.push_back({270, 2, {}, description, {}});
    e.push_back({273, 4, {stripOffset}, "", {}});
    e.push_back({277, 3, {1}, "", {}});
    e.push_back({278, 4, {height}, "", {}});
    e.push_back({279, 4, {stripBytes}, "", {}});
    return e;
}

}  // namespace fluoray::test
