// One Leica image: the <Image> element of a LIF or LOF file's XML (its dimension and
// channel descriptions, the tile scan attachment) and the reading of its voxels from the
// memory block that holds them. io/lif.h and io/lof.h are the two containers.
//
// Dimensions (DimID): 1 X, 2 Y, 3 Z, 4 T, 10 M (mosaic tiles); each with its element
// count, physical length and BytesInc (the stride in the memory block), so any storage
// order reads. Channels come from the channel descriptions, each at its own BytesInc
// offset; 8-bit channels are u8, 9- to 16-bit ones u16 (Resolution gives the bits used),
// DataType 1 (float) is f32. Spacing: |Length| / (N - 1) per axis, metres to microns.
// Channel colours: the LUT names (Red, Green, Blue, Cyan, Magenta, Yellow, Gray).
// Tiles are placed on one canvas at their stage positions (TileScanInfo PosX/PosY over
// the pixel size, FlipX/FlipY/SwapXY applied), later tiles over earlier ones; without
// positions, by their FieldX/FieldY grid; without either, in a row along x.
//
// Images with other dimensions (XZ or XT scans without Y, lambda sweeps: DimID 5 or 9,
// rotation and other DimIDs) are described with a refusal and not read.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <pugixml.hpp>

#include "core/dataset.h"

namespace fluoray::lif {

struct Dim {
    int id = 0;
    int64_t n = 1;
    double length = 0.0;
    std::string unit;
    uint64_t inc = 0;
};

struct Channel {
    int dataType = 0, resolution = 0;
    uint64_t inc = 0;
    std::string lut;
};

struct Tile {
    int fieldX = 0, fieldY = 0;
    double posX = 0.0, posY = 0.0;
    bool hasPos = false;
};

struct Image {
    std::string name;  // as listed (a LIF element path)
    std::vector<Dim> dims;
    std::vector<Channel> channels;
    std::string blockId;      // the memory block's name (LIF)
    uint64_t memorySize = 0;  // bytes of the memory block the image owns
    std::vector<Tile> tiles;
    bool flipX = false, flipY = false, swapXY = false;
    std::string refusal;  // why it cannot be rendered; "" when it can

    const Dim *D(int id) const {
        for (const Dim &d : dims)
            if (d.id == id) return &d;
        return nullptr;
    }
    int64_t N(int id) const {
        const Dim *d = D(id);
        return d ? d->n : 1;
    }
};

// The image described by `image` (an <Image> element), named `name`; blockId and
// memorySize are the container's to set. Throws fluoray::Error naming `path` when an
// attribute the layout needs does not parse; what fluoray cannot render goes to refusal.
Image ParseImage(const std::string &path, const pugi::xml_node &image, const std::string &name);

// A non-negative integer attribute; throws fluoray::Error naming `path`, the element and
// the attribute when it does not parse.
uint64_t AttrU64(const std::string &path, const pugi::xml_node &n, const char *name);

// "WxHxZ, Cc, Tt[, N tiles][, other dimensions][ (not readable: why)]", as `info` lists it.
std::string Shape(const Image &image);

// Reads `image` from `data` (its memory block, image.memorySize bytes) into `dataset`:
// voxels, spacing, channel names and colours, info.extra "calibrated" (and "tiles").
// `which` names the image in errors ("series 2 \"Stack\""). Throws fluoray::Error naming
// `path` when the image is refused or its strides address bytes beyond memorySize.
// Format and FinishDataset are left to the caller.
void ReadImage(const std::string &path, const Image &image, const uint8_t *data,
               const std::string &which, Dataset *dataset);

}  // namespace fluoray::lif
