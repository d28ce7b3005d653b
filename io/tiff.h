// TIFF on libtiff: the stack reader (plain multipage stacks and ImageJ hyperstacks) and a
// page-level TiffFile that the TIFF-based formats (OME-TIFF, LSM, OIB/OIF) build on.
// This folder's tiff*.cpp files are the only libtiff users.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "io/format.h"

namespace fluoray {

struct TiffPageInfo {
    int width = 0, height = 0;
    int bitsPerSample = 0;
    int samplesPerPixel = 1;
    int sampleFormat = 1;   // 1 uint, 2 int, 3 float (TIFF SampleFormat)
    int photometric = 1;    // TIFF Photometric (3 = palette)
    int planarConfig = 1;   // 1 contiguous, 2 separate
    int compression = 1;
    bool tiled = false;
    int subfileType = 0;    // TIFFTAG_SUBFILETYPE (1 = reduced-resolution thumbnail)
    double xResolution = 0, yResolution = 0;
    int resolutionUnit = 0;
    std::string imageDescription;
};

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
    // Raw bytes of a tag of a page (e.g. CZ_LSMINFO 34412); false when absent.
    bool TagBytes(int page, uint32_t tag, std::vector<uint8_t> *bytes) const;
    // Decodes one page into dst: width·height·samplesPerPixel samples of
    // bitsPerSample/8 bytes each, samples interleaved (planar pages are interleaved
    // here), rows top to bottom. dstBytes must equal that size.
    void ReadPage(int page, void *dst, size_t dstBytes) const;
    // Size of the file or buffer in bytes (bounds every allocation a reader makes).
    uint64_t FileSize() const { return fileSize_; }

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    std::string name_;
    uint64_t fileSize_ = 0;
};

// Reads a TIFF stack: plain multipage (each page a z slice), ImageJ hyperstacks
// (channels=, slices=, frames=, spacing=, unit=, min=, max= in the description),
// x/y resolution tags; palette pages are read as raw indices.
Dataset ReadTiffStack(const std::string &path, const ReadOptions &options = {});

}  // namespace fluoray
