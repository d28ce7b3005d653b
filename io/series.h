// File series: one dataset spread over many files of one folder, told apart by numbers
// in their names.
//
// Naming rule (FluoRender's 4D rule, widened to the common variants): a file name holds
// up to three numeric fields, each an id followed by digits:
//   time     "_T" (FluoRender's default), "--T" (BigDataProcessor: volume--C00--T84.tif),
//            "_t" (name_t0001.tif)
//   channel  "_C", "--C", "_ch", "_c"
//   plane    "_z", "_Z" (Leica's per-plane name_z000_ch00.tif: each file one z plane)
// All files of the folder whose names equal the given one except for those digits
// form the series, sorted numerically per field: the time field gives frames, the
// channel field channels and the plane field stacks the files along z.
#pragma once

#include <string>
#include <vector>

#include "core/dataset.h"
#include "io/format.h"

namespace fluoray {

struct SeriesMember {
    std::string path;
    // Field values from the name; -1 when the name has no such field.
    long t = -1, c = -1, z = -1;
};

// The members of the series `path` belongs to (itself included), sorted by (t, c, z);
// empty when its name has no series field or no other file of its folder matches.
std::vector<SeriesMember> FindSeries(const std::string &path);

// Reads a whole series found by FindSeries: each member through ReadDataset with
// options.series off. Throws naming the file when a member is missing (a hole in the
// t × c × z grid) or differs in size, type, channels or frames from the first.
Dataset ReadSeries(const std::string &path, const std::vector<SeriesMember> &members,
                   const ReadOptions &options = {});

// The series' numeric fields of a file name, for tests: the name with each field's
// digits replaced by '#' ("volume--C##--T#.tif"), or "" when it has none.
std::string SeriesPattern(const std::string &fileName);

}  // namespace fluoray
