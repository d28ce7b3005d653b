// Olympus OIF: a settings file (ini text, UTF-16 or UTF-8) and a folder NAME.oif.files of
// TIFFs named s_C001Z002T003.tif (1-based channel, plane and time indices). The settings
// give the axis sizes and calibration ([Axis N Parameters Common]: AxisCode, MaxSize,
// Start/EndPosition, Interval, UnitName), the significant bits ([Reference Image
// Parameter] ValidBitCounts) and channel names and wavelengths ([Channel N Parameters]).
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "io/format.h"

namespace fluoray {

class TiffFile;

// Settings text → section → key → value (quotes removed).
using IniSections = std::map<std::string, std::map<std::string, std::string>>;
// Decodes UTF-16LE (with or without BOM) or UTF-8 text and parses it.
IniSections ParseOlympusIni(const std::vector<uint8_t> &bytes);

// An opened TIFF of an OIF/OIB: for OIB the bytes it is read from live here too.
struct OifTiff {
    std::vector<uint8_t> bytes;
    std::unique_ptr<TiffFile> file;
    ~OifTiff();
};

// The OIF logic shared by OIF and OIB: `tiffNames` are the file names available (base
// names), `open` opens one of them.
Dataset ReadOifContent(const std::string &path, const std::string &format, const IniSections &ini,
                       const std::vector<std::string> &tiffNames,
                       const std::function<std::unique_ptr<OifTiff>(const std::string &)> &open,
                       const ReadOptions &options);

Dataset ReadOif(const std::string &path, const ReadOptions &options = {});

}  // namespace fluoray
