#include "io/mesh_file.h"

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/text.h"
#include "io/obj.h"
#include "io/ply.h"
#include "io/stl.h"

namespace fluoray {

namespace {

// One read of the file's size into one string (a stringstream copy took 5% of rendering a
// 1M-triangle OBJ with a volume: the file went through the stream's buffer twice).
std::string ReadWholeFile(const std::string &path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
        throw FileError(path, "is a directory, not a mesh file");
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in) throw FileError(path, "cannot open mesh file");
    const std::streamoff size = in.tellg();
    if (size < 0) throw FileError(path, "cannot read mesh file");
    std::string bytes(size_t(size), '\0');
    in.seekg(0);
    if (size > 0 && !in.read(bytes.data(), size)) throw FileError(path, "cannot read mesh file");
    return bytes;
}

}  // namespace

Mesh ReadMesh(const std::string &path) {
    std::string bytes = ReadWholeFile(path);
    const std::string ext = Lower(std::filesystem::path(path).extension().string());
    if (bytes.compare(0, 4, "ply\n") == 0 || bytes.compare(0, 5, "ply\r\n") == 0)
        return ParsePly(bytes, path);
    if (ext == ".stl") return ParseStl(bytes, path);
    if (ext == ".ply") return ParsePly(bytes, path);
    if (ext != ".obj" && !ext.empty() && bytes.compare(0, 5, "solid") == 0)
        return ParseStl(bytes, path);
    std::string dir = std::filesystem::path(path).parent_path().string();
    return ParseObj(bytes, path, dir.empty() ? "." : dir);
}

}  // namespace fluoray
