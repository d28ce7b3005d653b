// LazyDataset: a dataset whose time points are read when asked for. Opening reads
// headers only (for a TIFF stack or a series of TIFF stacks: the IFDs and the ImageJ
// description of the first file); ReadFrame(t) then reads the voxels of one time point:
//   - a series (io/series.h: name_T001.tif, volume--C00--T84.tif, ...): the files of
//     time point t, each read on its own, assembled like ReadSeries does;
//   - a 4D TIFF (ImageJ hyperstack with frames=): only the pages of time point t
//     (io/tiff_frames.h);
//   - an OME-Zarr store or Imaris file (io/multiscale.h): one level's chunks of time
//     point t;
//   - a raw NRRD (one data file, io/nrrd.h): the rows of time point t;
//   - any other file: read whole at open (formats without a frame-level reader yet),
//     ReadFrame copies one time point out.
// Time points are numbered as ReadDataset numbers them (0-based, sorted series numbers),
// so `--frame 7` means the same time point to `fluoray render` and `fluoray movie`.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "io/format.h"

namespace fluoray {

class LazyDataset {
  public:
    // Opens `path` (or a dataset address, io/format.h): with options.series, a file named like a series member stands for
    // the whole series. Throws fluoray::Error naming the file.
    static std::unique_ptr<LazyDataset> Open(const std::string &path,
                                             const ReadOptions &options = {});
    virtual ~LazyDataset() = default;

    const DatasetInfo &Info() const { return info_; }
    int Frames() const { return info_.frames; }
    int Channels() const { return info_.channels; }
    // Voxel bytes of one time point, all channels.
    uint64_t FrameBytes() const;
    // "series" (one file per time point), "tiff-frames" (pages of one 4D file),
    // "multiscale" (one level of an OME-Zarr or Imaris file, by region), "nrrd-frames"
    // (a raw NRRD, one time point's rows) or "resident"
    // (whole file read at open).
    virtual const char *Kind() const = 0;
    // The file holding time point t (the first of its files for a multi-file point).
    virtual std::string FrameFile(int t) const = 0;

    // The volumes (one per channel) of time point t. Thread safe. Throws fluoray::Error
    // whose message starts with the failing file and names the time point.
    std::vector<Volume> ReadFrame(int t) const;

    // Fixes the spec's value normalisation across time (section 7): the u16 maximum and
    // the f32 range of every later ReadFrame come from `reference` (one time point's
    // volumes) unless the file states its own, so frames of a movie are comparable and
    // bleaching shows as it is. Call before reading from several threads.
    void FixRange(const std::vector<Volume> &reference);

  protected:
    virtual std::vector<Volume> Read(int t) const = 0;
    DatasetInfo info_;
    ReadOptions options_;

  private:
    std::vector<float> fixedMax_;                      // u16, per channel
    std::vector<std::pair<float, float>> fixedRange_;  // f32, per channel
};

}  // namespace fluoray
