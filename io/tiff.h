// TIFF on libtiff: the stack reader (plain multipage stacks and ImageJ hyperstacks) and a
// page-level TiffFile that the TIFF-based formats (OME-TIFF, LSM, OIB/OIF) build on.
// This folder's tiff*.cpp files are the only libtiff users.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/image.h"
#include "io/format.h"

namespace fluoray {

struct TiffPageInfo {
    int width = 0, height = 0;
    int bitsPerSample = 0;
    int samplesPerPixel = 1;
    int sampleFormat = 1;  // 1 uint, 2 int, 3 float (TIFF SampleFormat)
    int photometric = 1;   // TIFF Photometric (3 = palette)
    int planarConfig = 1;  // 1 contiguous, 2 separate
    int compression = 1;
    int fillOrder = 1;  // 2: bits stored least significant first (libtiff reverses them)
    bool tiled = false;
    int subfileType = 0;  // TIFFTAG_SUBFILETYPE (1 = reduced-resolution thumbnail)
    double xResolution = 0, yResolution = 0;
    int resolutionUnit = 0;
    std::string imageDescription;
    // Layout, for readers that need the raw data (e.g. ImageJ's contiguous >4 GB files).
    uint64_t ifdOffset = 0;
    int rowsPerStrip = 0;               // strips only; clamped to height
    int tileWidth = 0, tileHeight = 0;  // tiles only
    // Per strip (or tile): file offset and stored byte count, in TIFF order (planar
    // separate: all chunks of sample 0, then sample 1, ...).
    std::vector<uint64_t> chunkOffsets, chunkByteCounts;
};

// One IFD entry as stored: TIFF field type, value count and the value bytes, each element
// converted to host byte order (RATIONALs as two 32-bit halves).
struct TiffTag {
    uint16_t type = 0;
    uint64_t count = 0;
    std::vector<uint8_t> bytes;
};

// Safety limits (see tiff.cpp). A compressed page may decode to at most
// MaxCompressionRatio(compression) × its stored bytes + kCompressionSlackBytes; an
// uncompressed one must store every byte it decodes to.
uint64_t MaxCompressionRatio(int compression);
constexpr uint64_t kCompressionSlackBytes = uint64_t(1) << 20;

// One open TIFF file (from disk or from memory). Page = IFD.
class TiffFile {
  public:
    // Opens a file; throws fluoray::Error naming `path` on failure.
    explicit TiffFile(const std::string &path);
    // Opens TIFF bytes held in memory (e.g. a stream inside an OIB); `name` is used in
    // error messages. The bytes must outlive the TiffFile.
    TiffFile(const std::string &name, const uint8_t *data, size_t size);
    ~TiffFile();
    TiffFile(const TiffFile &) = delete;
    TiffFile &operator=(const TiffFile &) = delete;

    const std::string &Name() const { return name_; }
    int PageCount() const;
    const TiffPageInfo &Page(int page) const;
    // Raw bytes of a tag of a page (e.g. CZ_LSMINFO 34412); false when absent. Read from
    // the IFD entry itself, so private tags work like any other; multi-byte elements are
    // in host byte order (see TiffTag).
    bool TagBytes(int page, uint32_t tag, std::vector<uint8_t> *bytes) const;
    bool Tag(int page, uint32_t tag, TiffTag *out) const;
    // Decodes one page into dst: width·height·samplesPerPixel samples of
    // bitsPerSample/8 bytes each, samples interleaved (planar pages are interleaved
    // here), rows top to bottom. dstBytes must equal that size. Multi-byte samples are
    // in host byte order. Thread safe (calls are serialised).
    void ReadPage(int page, void *dst, size_t dstBytes) const;
    // Throws unless the page's pixels can be decoded and are justified by the file (the
    // chunks lie inside it and, uncompressed, cover the page; compressed, within
    // MaxCompressionRatio). ReadPage checks this itself; a reader calls it for every page
    // before allocating.
    void CheckPageData(int page) const;
    // Reads n bytes at offset of the file or buffer; false when they lie outside it.
    bool ReadBytes(uint64_t offset, void *dst, size_t n) const;
    bool BigEndian() const;  // "MM" byte order
    bool InMemory() const;   // opened from bytes, not from a file on disk
    bool BigTiff() const;
    // Size of the file or buffer in bytes (bounds every allocation a reader makes).
    uint64_t FileSize() const { return fileSize_; }

    struct Impl;  // opaque: the byte source and the libtiff handle

  private:
    void Open();
    std::unique_ptr<Impl> impl_;
    std::string name_;
    uint64_t fileSize_ = 0;
};

// Reads a TIFF stack: plain multipage (each page a z slice), ImageJ hyperstacks
// (channels=, slices=, frames=, spacing=, unit=, min=, max= in the description),
// x/y resolution tags; palette pages are read as raw indices.
// Calibration rules, sample-type mapping and the size limits are stated in tiff_stack.cpp.
Dataset ReadTiffStack(const std::string &path, const ReadOptions &options = {});
// The same for an open file (e.g. a TIFF held in memory).
Dataset ReadTiffStack(const TiffFile &file, const ReadOptions &options = {});

// Rendered images, for image_io: one RGBA contiguous page, deflate-compressed, bits 8 or
// 16 (colour and alpha clamped to [0, 1], NaN → 0, stored as round(v·(2^bits − 1))) or 32
// (float, as is). `name` is the file error messages name.
void WriteTiffImage(const std::string &path, const std::string &name, const Image &image, int bits);
// Page 0 of a grey, RGB or RGBA TIFF of 8/16-bit integers (scaled to [0, 1]) or 32-bit
// floats (as stored); alpha 1 when absent; depth +infinity.
Image ReadTiffImage(const std::string &path);

}  // namespace fluoray
