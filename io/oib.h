// Olympus OIB: an OLE2 compound file (header, FAT with its DIFAT, directory, mini FAT and
// mini stream) holding OibInfo.txt, the main OIF settings and the per-channel/plane TIFF
// streams; read through the OIF logic of io/oif.h. CompoundFile is a small reader of
// its own with a bounds check on every sector, chain and size it follows.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "io/format.h"

namespace fluoray {

class CompoundFile {
  public:
    // Parses the header, FAT, mini FAT and directory of the bytes (which must outlive
    // this object); throws naming `name` on anything malformed.
    CompoundFile(std::string name, const uint8_t *data, size_t size);
    // Stream paths, storages separated by '/' ("Storage00001/Stream00001").
    std::vector<std::string> Streams() const;
    bool Has(const std::string &path) const;
    std::vector<uint8_t> Read(const std::string &path) const;

  private:
    struct Entry {
        std::string path;
        int type = 0;
        uint32_t start = 0;
        uint64_t size = 0;
    };
    std::vector<uint32_t> Chain(const std::vector<uint32_t> &fat, uint32_t start,
                                const char *what) const;
    std::vector<uint8_t> ReadChain(const std::vector<uint32_t> &fat, uint32_t start, uint64_t size,
                                   bool mini, const char *what) const;

    std::string name_;
    const uint8_t *data_;
    size_t size_;
    uint32_t sectorSize_ = 512, miniSectorSize_ = 64, miniCutoff_ = 4096;
    std::vector<uint32_t> fat_, miniFat_;
    std::vector<uint8_t> miniStream_;
    std::vector<Entry> entries_;
};

Dataset ReadOib(const std::string &path, const ReadOptions &options = {});

}  // namespace fluoray
