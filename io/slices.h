// Slice stacks: a z-stack stored as one 2D image per plane (PNG, JPEG or TIFF), and the
// single 2D images themselves as one-plane datasets.
//
// A stack is named by
//   - a folder: its PNG, JPEG and TIFF files (those of the most common extension when
//     several are present; hidden files skipped), in natural order (numbers in the
//     names compared as numbers: slice2 before slice10);
//   - a printf pattern ("img/slice_%04d.png", %d %i %Nd %0Nd): the files of its folder
//     whose names match, ordered by the number;
//   - a list file (".lst"): one path per line, relative to the list's folder, in the
//     order listed; blank lines and lines starting with '#' skipped.
// Every slice must hold one plane of the first slice's width, height, channels and
// sample type. Grey slices give one channel, RGB slices three. Spacing: ReadOptions
// spacing when given, else the first slice's own x/y calibration (TIFF resolution tags),
// else uncalibrated (FluoRender's defaults apply).
#pragma once

#include <string>
#include <vector>

#include "core/dataset.h"
#include "io/format.h"

namespace fluoray {

// True when `path` names a slice stack (a folder, a printf pattern or a .lst file)
// rather than one file.
bool IsSliceStackPath(const std::string &path);

// The slice files of a stack, in stack order; throws naming `path` when there are none.
std::vector<std::string> FindSlices(const std::string &path);

// Reads the stack named by `path`.
Dataset ReadSliceStack(const std::string &path, const ReadOptions &options = {});
// Reads the given slice files, in this order, as one stack; `name` names the stack in
// info and in errors.
Dataset ReadSliceFiles(const std::string &name, const std::vector<std::string> &files,
                       const ReadOptions &options = {});

// A grid of 2D image files, files[(t · channels + c) · planes + z], as one dataset: each
// file one plane of the first file's size and type; a file of k channels (RGB) gives k
// dataset channels. Format, spacing and FinishDataset are left to the caller; *first
// receives the first file's own description (its calibration, format).
Dataset ReadPlaneGrid(const std::string &name, const std::vector<std::string> &files, int planes,
                      int channels, int frames, const ReadOptions &options, DatasetInfo *first);

// One PNG or JPEG image as a dataset of one plane.
Dataset ReadPlaneImageFile(const std::string &path, const ReadOptions &options = {});

}  // namespace fluoray
