#include "io/lazy_dataset.h"

#include <algorithm>
#include <cstring>
#include <map>
#include <tuple>

#include "core/error.h"
#include "core/text.h"
#include "io/multiscale.h"
#include "io/nrrd.h"
#include "io/series.h"
#include "io/slices.h"
#include "io/tiff.h"
#include "io/tiff_frames.h"

namespace fluoray {

namespace {

bool IsTiff(const std::string &path) {
    return DetectFormat(path) == "tiff";
}

// One file's header: the frame-level TIFF layout when there is one, else the whole file
// read (its voxels dropped: the header of other formats costs a read today).
struct FileHeader {
    DatasetInfo info;
};

FileHeader ReadHeader(const std::string &path, const ReadOptions &one) {
    if (IsTiff(path)) {
        TiffFile file(path);
        TiffFrameLayout layout;
        if (ReadTiffFrameLayout(file, &layout)) return {layout.info};
    }
    return {ReadDataset(path, one).info};
}

// Time point t of one file, read on its own.
std::vector<Volume> ReadFileFrame(const std::string &path, int t, const ReadOptions &one) {
    if (IsTiff(path)) {
        TiffFile file(path);
        TiffFrameLayout layout;
        if (ReadTiffFrameLayout(file, &layout)) return ReadTiffFrame(file, layout, t, one);
    }
    Dataset d = ReadDataset(path, one);
    if (t >= d.info.frames)
        throw FileError(path, "holds " + std::to_string(d.info.frames) + " time points, expected " +
                                  std::to_string(t + 1));
    std::vector<Volume> out;
    for (int c = 0; c < d.info.channels; ++c) out.push_back(std::move(d.At(c, t)));
    return out;
}

std::string SizeText(glm::ivec3 s, VoxelType type) {
    return std::to_string(s.x) + "x" + std::to_string(s.y) + "x" + std::to_string(s.z) + " " +
           VoxelTypeName(type);
}

// A series of files (io/series.h), grid t × c × z; each time point's files read alone.
class SeriesDataset : public LazyDataset {
  public:
    SeriesDataset(const std::string &path, const std::vector<SeriesMember> &members,
                  const ReadOptions &options) {
        options_ = options;
        one_ = options;
        one_.series = false;
        path_ = path;
        pattern_ = SeriesPattern(BaseName(path));
        for (const SeriesMember &m : members)
            ts_.push_back(m.t), cs_.push_back(m.c), zs_.push_back(m.z);
        for (auto *v : {&ts_, &cs_, &zs_}) {
            std::sort(v->begin(), v->end());
            v->erase(std::unique(v->begin(), v->end()), v->end());
        }
        for (const SeriesMember &m : members)
            if (!grid_.emplace(std::make_tuple(m.t, m.c, m.z), m.path).second)
                throw FileError(m.path, "two series members share the same numbers (" +
                                            grid_[std::make_tuple(m.t, m.c, m.z)] + ")");
        // The header of the first member stands for every file (checked per frame).
        FileHeader h = ReadHeader(members.front().path, one_);
        fileZ_ = h.info.size.z, fileC_ = h.info.channels, fileT_ = h.info.frames;
        info_ = h.info;
        info_.path = path;
        info_.size.z = fileZ_ * int(zs_.size());
        info_.channels = fileC_ * int(cs_.size());
        info_.frames = fileT_ * int(ts_.size());
        info_.channelInfo.assign(size_t(info_.channels), {});
        for (int c = 0; c < fileC_ && c < int(h.info.channelInfo.size()); ++c)
            info_.channelInfo[size_t(c)] = h.info.channelInfo[size_t(c)];
        info_.extra.emplace_back("series files", std::to_string(members.size()));
        info_.extra.emplace_back("series pattern", pattern_);
    }
    const char *Kind() const override { return "series"; }
    std::string FrameFile(int t) const override {
        auto it = grid_.find(std::make_tuple(ts_[size_t(t / fileT_)], cs_[0], zs_[0]));
        return it != grid_.end() ? it->second : path_;
    }

  protected:
    std::vector<Volume> Read(int t) const override {
        const size_t ti = size_t(t / fileT_);
        const int tt = t % fileT_;
        const bool single = cs_.size() == 1 && zs_.size() == 1;
        std::vector<Volume> out;
        if (!single)
            for (int c = 0; c < info_.channels; ++c)
                out.emplace_back(info_.size, info_.type, info_.spacing, info_.unit);
        for (size_t ci = 0; ci < cs_.size(); ++ci)
            for (size_t zi = 0; zi < zs_.size(); ++zi) {
                auto it = grid_.find(std::make_tuple(ts_[ti], cs_[ci], zs_[zi]));
                if (it == grid_.end())
                    throw FileError(path_, "series member missing:" + Describe(ti, ci, zi) +
                                               " (pattern " + pattern_ + ")");
                std::vector<Volume> v = ReadFileFrame(it->second, tt, one_);
                const glm::ivec3 s = v.empty() ? glm::ivec3(0) : v[0].size;
                if (int(v.size()) != fileC_ || s.x != info_.size.x || s.y != info_.size.y ||
                    s.z != fileZ_ || v[0].type != info_.type)
                    throw FileError(
                        it->second,
                        "differs from the series' first member: " + std::to_string(v.size()) +
                            " channel(s) of " + SizeText(s, v.empty() ? info_.type : v[0].type) +
                            " vs " + std::to_string(fileC_) + " of " +
                            SizeText({info_.size.x, info_.size.y, fileZ_}, info_.type));
                if (single) return v;
                for (int c = 0; c < fileC_; ++c) {
                    Volume &dst = out[ci * size_t(fileC_) + size_t(c)];
                    const Volume &src = v[size_t(c)];
                    std::memcpy(dst.bytes.data() + zi * src.bytes.size(), src.bytes.data(),
                                src.bytes.size());
                    dst.headerMax = std::max(dst.headerMax, src.headerMax);
                    dst.headerMaxHolds = dst.headerMaxHolds || src.headerMaxHolds;
                }
            }
        for (Volume &v : out) {
            float headerMax = v.headerMax;
            v.ComputeRange();
            v.headerMax = headerMax;
            if (v.type == VoxelType::F32) {
                bool given = options_.rangeMin != options_.rangeMax;
                v.rangeMin = given ? options_.rangeMin : v.dataMin;
                v.rangeMax = given ? options_.rangeMax : v.dataMax;
            }
        }
        return out;
    }

  private:
    std::string Describe(size_t ti, size_t ci, size_t zi) const {
        std::string s;
        if (ts_[ti] >= 0) s += " T=" + std::to_string(ts_[ti]);
        if (cs_[ci] >= 0) s += " C=" + std::to_string(cs_[ci]);
        if (zs_[zi] >= 0) s += " Z=" + std::to_string(zs_[zi]);
        return s;
    }
    std::string path_, pattern_;
    ReadOptions one_;
    std::vector<long> ts_, cs_, zs_;
    std::map<std::tuple<long, long, long>, std::string> grid_;
    int fileZ_ = 1, fileC_ = 1, fileT_ = 1;
};

// One TIFF whose time points are read page by page.
class TiffFramesDataset : public LazyDataset {
  public:
    TiffFramesDataset(std::unique_ptr<TiffFile> file, TiffFrameLayout layout,
                      const ReadOptions &options)
        : file_(std::move(file)), layout_(std::move(layout)) {
        options_ = options;
        info_ = layout_.info;
    }
    const char *Kind() const override { return "tiff-frames"; }
    std::string FrameFile(int) const override { return file_->Name(); }

  protected:
    std::vector<Volume> Read(int t) const override {
        return ReadTiffFrame(*file_, layout_, t, options_);
    }

  private:
    std::unique_ptr<TiffFile> file_;
    TiffFrameLayout layout_;
};

// A multiresolution file (OME-Zarr, Imaris): one time point of one level read per frame.
class MultiscaleDataset : public LazyDataset {
  public:
    MultiscaleDataset(std::unique_ptr<MultiscaleImage> image, const ReadOptions &options)
        : image_(std::move(image)) {
        options_ = options;
        level_ = RequestedLevel(*image_, options);
        info_ = LevelDatasetInfo(*image_, level_);
    }
    const char *Kind() const override { return "multiscale"; }
    std::string FrameFile(int) const override { return info_.path; }

  protected:
    std::vector<Volume> Read(int t) const override {
        return ReadMultiscaleFrame(*image_, level_, t, options_);
    }

  private:
    std::unique_ptr<MultiscaleImage> image_;
    int level_ = 0;
};

// A raw NRRD (io/nrrd.h): one time point's samples read per frame, nothing at open.
class NrrdFramesDataset : public LazyDataset {
  public:
    NrrdFramesDataset(const std::string &path, DatasetInfo info, const ReadOptions &options)
        : path_(path) {
        options_ = options;
        info_ = std::move(info);
    }
    const char *Kind() const override { return "nrrd-frames"; }
    std::string FrameFile(int) const override { return path_; }

  protected:
    std::vector<Volume> Read(int t) const override {
        std::vector<Volume> out;
        for (int c = 0; c < info_.channels; ++c) {
            std::shared_ptr<BrickSource> src = OpenNrrdBrickSource(path_, options_, c, t);
            if (!src) throw FileError(path_, "no longer a raw NRRD");
            Volume v = src->Read(WholeBox(info_.size));
            // ReadNrrd's ranges (io/samples.h FinishDataset).
            v.ComputeRange();
            if (v.type == VoxelType::F32 && options_.rangeMin != options_.rangeMax)
                v.rangeMin = options_.rangeMin, v.rangeMax = options_.rangeMax;
            out.push_back(std::move(v));
        }
        return out;
    }

  private:
    std::string path_;
};

// Any other file: read whole at open.
class ResidentDataset : public LazyDataset {
  public:
    ResidentDataset(Dataset data, const ReadOptions &options) : data_(std::move(data)) {
        options_ = options;
        info_ = data_.info;
    }
    const char *Kind() const override { return "resident"; }
    std::string FrameFile(int) const override { return info_.path; }

  protected:
    std::vector<Volume> Read(int t) const override {
        std::vector<Volume> out;
        for (int c = 0; c < info_.channels; ++c) out.push_back(data_.At(c, t));
        return out;
    }

  private:
    Dataset data_;
};

}  // namespace

namespace {

std::unique_ptr<LazyDataset> OpenAsStored(const std::string &path, const ReadOptions &options) {
    if (IsMultiscalePath(path))
        return std::make_unique<MultiscaleDataset>(OpenMultiscale(path, options), options);
    if (IsSliceStackPath(path)) {
        ReadOptions one = options;
        one.series = false;
        return std::make_unique<ResidentDataset>(ReadDataset(path, one), one);
    }
    {
        std::FILE *f = std::fopen(path.c_str(), "rb");
        if (!f) throw FileError(path, "cannot open: " + std::string(std::strerror(errno)));
        std::fclose(f);
    }
    if (options.series) {
        std::vector<SeriesMember> members = FindSeries(path);
        if (!members.empty()) return std::make_unique<SeriesDataset>(path, members, options);
    }
    ReadOptions one = options;
    one.series = false;
    if (IsTiff(path)) {
        auto file = std::make_unique<TiffFile>(path);
        TiffFrameLayout layout;
        if (ReadTiffFrameLayout(*file, &layout))
            return std::make_unique<TiffFramesDataset>(std::move(file), std::move(layout), one);
    }
    if (DetectFormat(path) == "nrrd") {
        DatasetInfo info;
        if (ReadNrrdRawInfo(path, &info))
            return std::make_unique<NrrdFramesDataset>(path, std::move(info), one);
    }
    return std::make_unique<ResidentDataset>(ReadDataset(path, one), one);
}

}  // namespace

std::unique_ptr<LazyDataset> LazyDataset::Open(const std::string &address,
                                               const ReadOptions &options) {
    // A dataset address's series replaces the options' (io/format.h).
    // Files are read as stored; the spec's default spacing is applied once here, to the
    // header, and ReadFrame gives every volume the header's spacing (as ReadDataset does).
    ReadOptions stored = options;
    const std::string path = ResolveDatasetAddress(address, &stored);
    stored.defaultSpacing = false;
    std::unique_ptr<LazyDataset> ds = OpenAsStored(path, stored);
    if (options.defaultSpacing) {
        Dataset shell;
        shell.info = ds->info_;
        ApplySpacingDefaults(shell);
        ds->info_ = shell.info;
    }
    return ds;
}

uint64_t LazyDataset::FrameBytes() const {
    return uint64_t(info_.size.x) * uint64_t(info_.size.y) * uint64_t(info_.size.z) *
           uint64_t(info_.channels) * VoxelBytes(info_.type);
}

std::vector<Volume> LazyDataset::ReadFrame(int t) const {
    if (t < 0 || t >= info_.frames)
        throw FileError(info_.path, "time point " + std::to_string(t) + " does not exist (" +
                                        std::to_string(info_.frames) + " time points)");
    std::vector<Volume> volumes;
    try {
        volumes = Read(t);
    } catch (const Error &e) {
        // The reader's message starts with the failing file; add which time point it is.
        throw Error(std::string(e.what()) + " (time point " + std::to_string(t) + " of " +
                    std::to_string(info_.frames) + ")");
    }
    for (size_t c = 0; c < volumes.size(); ++c) {
        Volume &v = volumes[c];
        v.spacing = info_.spacing;
        if (v.type == VoxelType::U16 && c < fixedMax_.size())
            v.headerMax = std::max(v.headerMax, fixedMax_[c]);
        if (v.type == VoxelType::F32 && c < fixedRange_.size() &&
            options_.rangeMin == options_.rangeMax)
            v.rangeMin = fixedRange_[c].first, v.rangeMax = fixedRange_[c].second;
    }
    return volumes;
}

void LazyDataset::FixRange(const std::vector<Volume> &reference) {
    fixedMax_.clear();
    fixedRange_.clear();
    for (const Volume &v : reference) {
        fixedMax_.push_back(v.type == VoxelType::U16 ? MaxValue(v) : 0.0f);
        fixedRange_.push_back({v.rangeMin, v.rangeMax});
    }
}

}  // namespace fluoray
