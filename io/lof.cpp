#include "io/lof.h"

#include <algorithm>

#include <pugixml.hpp>

#include "core/error.h"
#include "core/text.h"
#include "io/file_bytes.h"
#include "io/lif_image.h"
#include "io/samples.h"

namespace fluoray {

namespace {

constexpr uint32_t kBlockMagic = 0x70;
constexpr uint8_t kMarker = 0x2A;
const char kTypeName[] = "LMS_Object_File";

// A block's UTF-16LE text of `count` code units, ASCII only (the type name).
std::string AsciiUtf16(const ByteView &v, uint64_t offset, uint64_t count, const char *what) {
    const uint8_t *p = v.Bytes(offset, 2 * count, what);
    std::string s;
    for (uint64_t i = 0; i < count; ++i) s.push_back(p[2 * i + 1] ? '?' : char(p[2 * i]));
    return s;
}

void ExpectMarker(const ByteView &v, uint64_t at, const char *what) {
    if (v.U8(at, what) != kMarker)
        throw FileError(v.Name(), std::string("no 0x2A marker before the ") + what + " at offset " +
                                      std::to_string(at));
}

}  // namespace

Dataset ReadLof(const std::string &path, const ReadOptions &options) {
    MappedFile file(path);
    ByteView v(path, file.Data(), file.Size());

    // Step 1: the header block: type name, versions, memory size.
    if (v.Size() < 13 || v.U32(0, "header") != kBlockMagic || v.U8(8, "header") != kMarker)
        throw FileError(path, "not a LOF file (no 0x70 header block)");
    const uint64_t nameUnits = v.U32(9, "header");
    if (nameUnits > 256) throw FileError(path, "not a LOF file (header text too long)");
    const std::string type = AsciiUtf16(v, 13, nameUnits, "header text");
    if (type != kTypeName)
        throw FileError(path,
                        "not a LOF file (header says \"" + type + "\", not " + kTypeName + ")");
    uint64_t o = 13 + 2 * nameUnits;
    ExpectMarker(v, o, "major version");
    const uint32_t major = v.U32(o + 1, "major version");
    ExpectMarker(v, o + 5, "minor version");
    const uint32_t minor = v.U32(o + 6, "minor version");
    ExpectMarker(v, o + 10, "memory size");
    const uint64_t memorySize = v.U64(o + 11, "memory size");
    const uint64_t memoryAt = o + 19;
    if (memorySize > v.Size() - std::min<uint64_t>(memoryAt, v.Size()))
        throw FileError(path, "truncated: the memory block of " + std::to_string(memorySize) +
                                  " bytes at offset " + std::to_string(memoryAt) +
                                  " runs past the end of the file (" + std::to_string(v.Size()) +
                                  " bytes)");

    // Step 2: the XML block after the memory.
    const uint64_t x = memoryAt + memorySize;
    if (v.U32(x, "XML block") != kBlockMagic || v.U8(x + 8, "XML block") != kMarker)
        throw FileError(path, "no XML block marker at offset " + std::to_string(x) +
                                  ", after the memory block");
    const uint64_t units = v.U32(x + 9, "XML block");
    const uint8_t *xml = v.Bytes(x + 13, 2 * units, "XML block");
    pugi::xml_document doc;
    const pugi::xml_parse_result r =
        doc.load_buffer(xml, size_t(2 * units), pugi::parse_default, pugi::encoding_utf16_le);
    if (!r)
        throw FileError(path, std::string("XML does not parse: ") + r.description() +
                                  " at character " + std::to_string(r.offset / 2));
    pugi::xml_node element = doc.child("LMSDataContainerHeader").child("Element");
    pugi::xml_node data = element ? element.child("Data") : doc.child("Data");
    const pugi::xml_node image = data.child("Image");
    if (!image.child("ImageDescription"))
        throw FileError(path, "XML has no Data/Image/ImageDescription");

    // Step 3: the image, read from the memory block (io/lif_image.h).
    std::string name = element.attribute("Name").as_string();
    if (name.empty()) name = BaseName(path);
    lif::Image im = lif::ParseImage(path, image, name);
    im.memorySize = memorySize;
    Dataset dataset;
    lif::ReadImage(path, im, v.Bytes(memoryAt, memorySize, "memory block"),
                   "image \"" + name + "\"", &dataset);
    DatasetInfo &info = dataset.info;
    info.format = "lof";
    info.extra.emplace_back("lof version", std::to_string(major) + "." + std::to_string(minor));
    info.extra.emplace_back("image", name + ": " + lif::Shape(im));
    FinishDataset(&dataset, options);
    return dataset;
}

}  // namespace fluoray
