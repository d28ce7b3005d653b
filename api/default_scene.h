// The scene FluoRender builds when it opens data files (spec sections 1, 6 and 7): what
// `fluoray render FILE`, a new `fluoray serve` session and `fluoray.Scene.from_data` show
// before anyone changes a parameter. Front doors apply their own overrides on top.
#pragma once

#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/scene.h"

namespace fluoray {

// Where the default channel colours come from.
//   File: a channel whose file states its colour (ChannelInfo::hasColor: LIF and LOF LUTs,
//         CZI, LSM, ND2, OME-TIFF, OME-Zarr and Imaris channel colours, RGB slices) shows that
//         colour; every other channel, and a stated black (which would hide it), takes
//         FluoRender's colour for its place in the scene.
//   Spec: FluoRender's colours for every channel (spec section 7: one channel white;
//         several red, green, blue, then white), as FluoRender shows a data file.
enum class ChannelColors { File, Spec };
const char *ChannelColorsName(ChannelColors colors);
// "file" or "spec"; false for anything else.
bool ParseChannelColors(const std::string &text, ChannelColors *colors);

// Every channel of each file (or only `channel`, when ≥ 0) in one composite group named
// "default", in file then channel order, coloured as `colors` says, the shipped transfer
// function, DVR, and an image 512 pixels on the long side with the first file's x-y
// aspect. `infos[i]` describes `files[i]`. Throws fluoray::Error naming the file when
// `channel` is not one of its channels or a file has none.
Scene DefaultScene(const std::vector<std::string> &files, const std::vector<DatasetInfo> &infos,
                   int channel = -1, ChannelColors colors = ChannelColors::File);

// The default image size for a volume of `info`: 512 on the long side, its x-y aspect.
void DefaultImageSize(const DatasetInfo &info, int *width, int *height);

}  // namespace fluoray
