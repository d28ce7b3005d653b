// Opening data files: format detection and the one entry point the CLI calls.
// Every reader reports failure as fluoray::Error with a message that starts with the
// file's path and says what is wrong ("x.tif: truncated: strip 3 ends past the file").
#pragma once

#include <string>

#include "core/dataset.h"

namespace fluoray {

struct ReadOptions {
    bool series = true;  // treat a file of a time series (name_T001...) as the whole series
    // f32 data: map [rangeMin, rangeMax] to x in [0, 1]; when equal, the data's range.
    float rangeMin = 0.0f, rangeMax = 0.0f;
    // Files that hold several images (LIF images, CZI scenes): which one to read, by
    // 0-based index or, when seriesName is not empty, by name. Their readers list every
    // series in info.extra ("series N": name and shape).
    int seriesIndex = 0;
    std::string seriesName;
    // Voxel size for data that state none (slice stacks), per axis; 0 = not given.
    glm::dvec3 spacing{0.0};
    // Axes the file does not calibrate take the spec's default spacing (1, 1, 3), as
    // FluoRender does (spec section 1, "Defaults"). Off: they stay as the reader left them.
    bool defaultSpacing = true;
    // Multiresolution files (OME-Zarr, Imaris IMS): the level to read, 0 the finest;
    // -1 = not forced: ReadDataset reads level 0, renderers pick the level by the
    // level-of-detail rule (api/level_of_detail.h). A level the file lacks is an error.
    int level = -1;
};

// Sets the series options from a selection as `--series` and scene files give it: a
// 0-based index (digits) or a name; "" leaves them. Throws fluoray::Error for an index
// beyond 2^30 or a selection that is only blanks.
void SelectSeries(const std::string &selection, ReadOptions *options);

// A data file with a series of its own (a scene channel's VolumeRef::series): the one
// string that names that dataset to ReadDataset, LazyDataset::Open and the volume
// providers' caches. The file itself when `series` is "", else FILE, the character
// 0x1F, SERIES (no file name holds a 0x1F).
std::string DatasetAddress(const std::string &file, const std::string &series);
// Splits an address into its file and series ("" when it has none).
void SplitDatasetAddress(const std::string &address, std::string *file, std::string *series);
// The file of an address, with its series (if any) selected in `options` over theirs.
std::string ResolveDatasetAddress(const std::string &address, ReadOptions *options);

// The format name used by ReadDataset for this file ("tiff", "nrrd", "czi", ...), decided
// from the file's magic bytes first and its extension second; "" when unknown.
std::string DetectFormat(const std::string &path);

// Gives the axes a dataset's file does not calibrate (DatasetInfo::spacingFromFile false;
// extra "calibrated" naming the axes that are) the spec's default spacing (1, 1, 3).
void ApplySpacingDefaults(Dataset &dataset);

// Reads every channel and time point of a file into memory. `path` may be a dataset
// address (above): its series then replaces the options' series.
Dataset ReadDataset(const std::string &path, const ReadOptions &options = {});

}  // namespace fluoray
