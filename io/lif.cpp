#include "io/lif.h"

#include <map>

#include <pugixml.hpp>

#include "core/error.h"
#include "io/file_bytes.h"
#include "io/lif_image.h"
#include "io/samples.h"

namespace fluoray {

namespace {

using lif::Image;

// LIF Structures ------------------------------------------------------------------------
// The file opens with a header block: u32 0x70, u32 length, u8 0x2A, u32 n, then the XML
// as n UTF-16LE code units. Memory blocks follow: u32 0x70, u32 length, u8 0x2A, the
// block's size (u32 in version 1, u64 in version 2), u8 0x2A, u32 n, the block's name as
// n UTF-16LE code units, then the block's bytes.
constexpr uint32_t kBlockMagic = 0x70;
constexpr uint8_t kMarker = 0x2A;

struct Block {
    uint64_t offset = 0, size = 0;
};

// Reads `count` UTF-16LE code units of ASCII names (memory block names).
std::string AsciiUtf16(const ByteView &v, uint64_t offset, uint64_t count, const char *what) {
    const uint8_t *p = v.Bytes(offset, 2 * count, what);
    std::string s;
    for (uint64_t i = 0; i < count; ++i) s.push_back(char(p[2 * i]));
    return s;
}

// The memory blocks after the header, by name.
std::map<std::string, Block> ReadBlocks(const ByteView &v, uint64_t o) {
    std::map<std::string, Block> blocks;
    while (o < v.Size()) {
        const std::string at = " at offset " + std::to_string(o);
        if (v.U32(o, "memory block") != kBlockMagic || v.U8(o + 8, "memory block") != kMarker)
            throw FileError(v.Name(), "no memory block marker" + at);
        uint64_t size = 0, nameAt = 0;
        if (v.U8(o + 13, "memory block") == kMarker) {  // version 1: u32 size
            size = v.U32(o + 9, "memory block");
            nameAt = o + 14;
        } else if (v.U8(o + 17, "memory block") == kMarker) {  // version 2: u64 size
            size = v.U64(o + 9, "memory block");
            nameAt = o + 18;
        } else {
            throw FileError(v.Name(), "memory block" + at + " has no size marker");
        }
        const uint64_t n = v.U32(nameAt, "memory block name");
        const std::string name = AsciiUtf16(v, nameAt + 4, n, "memory block name");
        const uint64_t data = nameAt + 4 + 2 * n;
        if (size > v.Size() - std::min<uint64_t>(data, v.Size()))
            throw FileError(v.Name(),
                            "truncated: memory block " + name + at + " holds " +
                                std::to_string(size) + " bytes, the file ends " +
                                std::to_string(v.Size() - std::min(data, uint64_t(v.Size()))) +
                                " bytes after its start");
        blocks[name] = {data, size};
        o = data + size;
    }
    return blocks;
}

// The element tree below the root, depth first, as readers list LIF images.
void CollectImages(const std::string &path, const pugi::xml_node &element,
                   const std::string &prefix, std::vector<Image> *images, int depth) {
    if (depth > 64) throw FileError(path, "XML: elements nested deeper than 64 levels");
    for (pugi::xml_node child : element.child("Children").children("Element")) {
        const std::string name = prefix + child.attribute("Name").as_string();
        const pugi::xml_node image = child.child("Data").child("Image");
        const pugi::xml_node memory = child.child("Memory");
        if (image.child("ImageDescription") && lif::AttrU64(path, memory, "Size") > 0) {
            images->push_back(lif::ParseImage(path, image, name));
            images->back().blockId = memory.attribute("MemoryBlockID").as_string();
            images->back().memorySize = lif::AttrU64(path, memory, "Size");
        }
        CollectImages(path, child, name + "/", images, depth + 1);
    }
}

}  // namespace

Dataset ReadLif(const std::string &path, const ReadOptions &options) {
    MappedFile file(path);
    ByteView v(path, file.Data(), file.Size());
    if (v.Size() < 13 || v.U32(0, "header") != kBlockMagic || v.U8(8, "header") != kMarker)
        throw FileError(path, "not a LIF file (no 0x70 header block)");

    // Step 1: the XML header (UTF-16LE), then the memory blocks after it.
    const uint64_t units = v.U32(9, "header");
    const uint8_t *xml = v.Bytes(13, 2 * units, "XML header");
    pugi::xml_document doc;
    const pugi::xml_parse_result r =
        doc.load_buffer(xml, size_t(2 * units), pugi::parse_default, pugi::encoding_utf16_le);
    if (!r)
        throw FileError(path, std::string("XML header does not parse: ") + r.description() +
                                  " at character " + std::to_string(r.offset / 2));
    const pugi::xml_node top = doc.child("LMSDataContainerHeader");
    if (!top) throw FileError(path, "XML header has no LMSDataContainerHeader");
    const std::map<std::string, Block> blocks = ReadBlocks(v, 13 + 2 * units);

    // Step 2: the series, and the one asked for.
    std::vector<Image> images;
    for (pugi::xml_node root : top.children("Element")) CollectImages(path, root, "", &images, 0);
    if (images.empty()) throw FileError(path, "no images in the XML header");
    int index = options.seriesIndex;
    if (!options.seriesName.empty()) {
        index = -1;
        for (size_t i = 0; i < images.size() && index < 0; ++i) {
            const std::string &n = images[i].name;
            const size_t slash = n.find_last_of('/');
            if (n == options.seriesName ||
                (slash != std::string::npos && n.substr(slash + 1) == options.seriesName))
                index = int(i);
        }
        if (index < 0)
            throw FileError(path, "no series named \"" + options.seriesName + "\" (" +
                                      std::to_string(images.size()) +
                                      " series; fluoray info lists them)");
    }
    if (index < 0 || index >= int(images.size()))
        throw FileError(path, "series " + std::to_string(index) + " requested, the file has " +
                                  std::to_string(images.size()));
    const Image &im = images[size_t(index)];
    const std::string which = "series " + std::to_string(index) + " \"" + im.name + "\"";
    if (!im.refusal.empty()) throw FileError(path, which + " cannot be read: " + im.refusal);

    // Step 3: the image's memory block, and the image read from it (io/lif_image.h).
    auto blockIt = blocks.find(im.blockId);
    if (blockIt == blocks.end())
        throw FileError(path, which + ": memory block \"" + im.blockId + "\" is not in the file");
    const Block block = blockIt->second;
    if (block.size < im.memorySize)
        throw FileError(path, which + ": XML says " + std::to_string(im.memorySize) +
                                  " bytes, memory block " + im.blockId + " holds " +
                                  std::to_string(block.size));
    Dataset dataset;
    lif::ReadImage(path, im, v.Bytes(block.offset, im.memorySize, "memory block"), which, &dataset);
    DatasetInfo &info = dataset.info;
    info.format = "lif";

    // Step 4: what `info` shows of the file.
    info.extra.emplace_back("lif version", top.attribute("Version").as_string());
    info.extra.emplace_back("series", std::to_string(images.size()));
    for (size_t i = 0; i < images.size(); ++i)
        info.extra.emplace_back("series " + std::to_string(i),
                                images[i].name + ": " + lif::Shape(images[i]));
    info.extra.emplace_back("series read", std::to_string(index) + " " + im.name);
    FinishDataset(&dataset, options);
    return dataset;
}

}  // namespace fluoray
