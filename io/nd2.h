// Nikon ND2, version 3 (the "LV" binary metadata): the chunk map at the file's end,
// ImageAttributesLV (size, components, bits in memory and significant bits),
// ImageMetadataLV (the experiment loops: T, Z, XY positions), ImageMetadataSeqLV|0
// (xy calibration, channel names and colours), and the ImageDataSeq|N frames: an 8-byte
// timestamp, then rows of interleaved components, zlib-compressed when the attributes
// say "lossless". Frame N is the row-major index over the loops, outermost first. The
// first XY position is read; the position count is reported in info.extra.
#pragma once

#include <string>

#include "core/dataset.h"
#include "io/format.h"

namespace fluoray {

Dataset ReadNd2(const std::string &path, const ReadOptions &options = {});

// The LV variant tree, exposed for tests: each node has a name (UTF-8), a type (1 bool,
// 2 i32, 3 u32, 4 i64, 5 u64, 6 double, 7 pointer, 8 string, 9 bytes, 11 level), a
// number or string, and children for levels.
struct Nd2Node {
    std::string name;
    int type = 0;
    double number = 0.0;
    std::string text;
    std::vector<Nd2Node> children;

    const Nd2Node *Child(const std::string &childName) const;
    double Number(const std::string &childName, double fallback = 0.0) const;
};
// Parses LV bytes; `name` is used in error messages.
Nd2Node ParseNd2Lv(const std::string &name, const uint8_t *data, size_t size);

}  // namespace fluoray
