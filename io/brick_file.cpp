#include "io/brick_file.h"

#include "io/multiscale.h"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <mutex>
#include <vector>

#include "core/error.h"
#include "io/lsm.h"
#include "io/nrrd.h"
#include "io/ome_tiff.h"
#include "io/tiff.h"
#include "io/tiff_frames.h"

namespace fluoray {

namespace {

// TIFF ---------------------------------------------------------------------------------

class TiffBrickSource final : public BrickSource {
  public:
    TiffBrickSource(std::unique_ptr<TiffFile> file, TiffFrameLayout layout,
                    const ReadOptions &options, int channel, int frame)
        : file_(std::move(file)), layout_(std::move(layout)), channel_(channel), frame_(frame) {
        const DatasetInfo &info = layout_.info;
        if (channel < 0 || channel >= layout_.nc)
            throw FileError(file_->Name(), "channel " + std::to_string(channel) +
                                               " does not exist (" + std::to_string(layout_.nc) +
                                               " channels)");
        if (frame < 0 || frame >= layout_.nt)
            throw FileError(file_->Name(), "time point " + std::to_string(frame) +
                                               " does not exist (" + std::to_string(layout_.nt) +
                                               " time points)");
        // The spacing ReadDataset gives (io/format.h, ApplySpacingDefaults).
        Dataset shape;
        shape.info = info;
        if (options.defaultSpacing) ApplySpacingDefaults(shape);
        header_.size = info.size;
        header_.type = info.type;
        header_.spacing = shape.info.spacing;
        header_.unit = info.unit;
        header_.headerMax = layout_.headerMax;
        header_.headerMaxHolds = layout_.headerMaxHolds;
        if (info.type == VoxelType::F32 && options.rangeMin != options.rangeMax) {
            header_.rangeMin = options.rangeMin, header_.rangeMax = options.rangeMax;
            header_.rangeGiven = true;
        }
        // Every page of this channel and time point must be justified by the file before
        // anything is allocated for it.
        for (int z = 0; z < info.size.z; ++z) file_->CheckPageData(Page(z));
        const TiffPageInfo &p = file_->Page(Page(0));
        if (p.tiled)
            chunk_ = glm::ivec3(p.tileWidth, p.tileHeight, 1);
        else if (p.compression != 1)
            chunk_ = glm::ivec3(p.width, std::max(1, p.rowsPerStrip), 1);
    }

    const VolumeHeader &Header() const override { return header_; }
    glm::ivec3 ChunkShape() const override { return chunk_; }
    std::string Name() const override { return file_->Name(); }
    size_t BytesRead() const override { return bytesRead_.load(); }

    Volume Read(const VoxelBox &box) const override {
        CheckBrickBox(*this, box);
        std::lock_guard<std::mutex> lock(mutex_);  // one read at a time: span_ is shared
        const glm::ivec3 s = box.Size();
        Volume out(s, header_.type, header_.spacing, header_.unit);
        ApplyRange(header_, &out);
        const size_t vb = VoxelBytes(header_.type);
        const size_t rowBytes = size_t(s.x) * vb;
        std::vector<std::byte> plane;
        for (int z = 0; z < s.z; ++z) {
            const int page = Page(box.lo.z + z);
            const TiffPageInfo &p = file_->Page(page);
            std::byte *dst = out.bytes.data() + size_t(z) * size_t(s.y) * rowBytes;
            if (p.compression == 1 && !p.tiled && p.fillOrder == 1 && p.planarConfig == 1 &&
                p.rowsPerStrip > 0) {
                // Uncompressed strips: the box's rows straight from the file, runs of rows
                // that follow each other in the file (a strip, or strips stored in order)
                // in one read of at most kSpanBytes, then the box's columns kept.
                const size_t pageRow = size_t(p.width) * vb;
                auto rowOffset = [&](int row) -> uint64_t {
                    const size_t strip = size_t(row / p.rowsPerStrip);
                    if (strip >= p.chunkOffsets.size())
                        throw FileError(Name(), "page " + std::to_string(page) + ": strip " +
                                                    std::to_string(strip) + " missing");
                    return p.chunkOffsets[strip] + uint64_t(row % p.rowsPerStrip) * pageRow;
                };
                const size_t maxRows = std::max<size_t>(1, kSpanBytes / pageRow);
                for (int y = 0; y < s.y;) {
                    const uint64_t first = rowOffset(box.lo.y + y);
                    int n = 1;
                    while (y + n < s.y && size_t(n) < maxRows &&
                           rowOffset(box.lo.y + y + n) == first + uint64_t(n) * pageRow)
                        ++n;
                    // From the box's first column of the first row to its last of the last.
                    const uint64_t at = first + uint64_t(box.lo.x) * vb;
                    const size_t span = size_t(n - 1) * pageRow + rowBytes;
                    span_.resize(span);
                    if (!file_->ReadBytes(at, span_.data(), span))
                        throw FileError(Name(), "truncated: page " + std::to_string(page) +
                                                    " rows from " + std::to_string(box.lo.y + y) +
                                                    " lie past the end of the file");
                    for (int k = 0; k < n; ++k) {
                        std::byte *d = dst + size_t(y + k) * rowBytes;
                        std::memcpy(d, span_.data() + size_t(k) * pageRow, rowBytes);
                        if (file_->BigEndian() && vb > 1) SwapBytes(d, size_t(s.x), vb);
                    }
                    bytesRead_ += span;
                    y += n;
                }
            } else {
                // Compressed or tiled: the page decoded whole, the box cut out of it.
                const size_t planeBytes = size_t(p.width) * size_t(p.height) * vb;
                plane.resize(planeBytes);
                file_->ReadPage(page, plane.data(), planeBytes);
                for (int y = 0; y < s.y; ++y)
                    std::memcpy(
                        dst + size_t(y) * rowBytes,
                        plane.data() +
                            (size_t(box.lo.y + y) * size_t(p.width) + size_t(box.lo.x)) * vb,
                        rowBytes);
                bytesRead_ += planeBytes;
            }
        }
        return out;
    }

  private:
    int Page(int z) const {
        return layout_
            .pages[(size_t(frame_) * size_t(layout_.nz) + size_t(z)) * size_t(layout_.nc) +
                   size_t(channel_)];
    }
    static void SwapBytes(std::byte *p, size_t n, size_t vb) {
        for (size_t i = 0; i < n; ++i) std::reverse(p + i * vb, p + (i + 1) * vb);
    }

    static constexpr size_t kSpanBytes = size_t(4) << 20;

    std::unique_ptr<TiffFile> file_;
    TiffFrameLayout layout_;
    int channel_, frame_;
    VolumeHeader header_;
    glm::ivec3 chunk_{0};
    mutable std::atomic<size_t> bytesRead_{0};
    mutable std::mutex mutex_;
    mutable std::vector<std::byte> span_;  // scratch for the runs of rows
};

std::shared_ptr<BrickSource> OpenTiff(const std::string &path, const ReadOptions &options,
                                      int channel, int frame) {
    auto file = std::make_unique<TiffFile>(path);
    // OME-TIFF and LSM carry their own layouts and calibration: their readers', not this.
    if (IsOmeTiff(*file) || IsLsm(*file)) return nullptr;
    TiffFrameLayout layout;
    if (!ReadTiffFrameLayout(*file, &layout)) return nullptr;
    return std::make_shared<TiffBrickSource>(std::move(file), std::move(layout), options, channel,
                                             frame);
}

}  // namespace

std::shared_ptr<BrickSource> OpenFileBrickSource(const std::string &path,
                                                 const ReadOptions &options, int channel,
                                                 int frame) {
    const std::string format = DetectFormat(path);
    if (format == "tiff") return OpenTiff(path, options, channel, frame);
    if (format == "nrrd") return OpenNrrdBrickSource(path, options, channel, frame);
    if (format == "ome-zarr" || format == "ims") {
        // One level (ReadOptions::level, else 0): only the chunks or hyperslab a box needs.
        std::shared_ptr<const MultiscaleImage> image = OpenMultiscale(path, options);
        return MultiscaleBrickSource(image, RequestedLevel(*image, options), channel, frame,
                                     options.defaultSpacing);
    }
    return nullptr;
}

std::shared_ptr<BrickSource> OpenBrickSource(const std::string &path, const ReadOptions &options,
                                             int channel, int frame) {
    if (std::shared_ptr<BrickSource> s = OpenFileBrickSource(path, options, channel, frame))
        return s;
    ReadOptions one = options;
    one.series = false;  // this file, not the series it may belong to
    Dataset ds = ReadDataset(path, one);
    if (channel < 0 || channel >= ds.info.channels || frame < 0 || frame >= ds.info.frames)
        throw FileError(path, "channel " + std::to_string(channel) + " at time point " +
                                  std::to_string(frame) + " does not exist (" +
                                  std::to_string(ds.info.channels) + " channels, " +
                                  std::to_string(ds.info.frames) + " time points)");
    return InMemoryBrickSource(std::make_shared<const Volume>(std::move(ds.At(channel, frame))));
}

}  // namespace fluoray
