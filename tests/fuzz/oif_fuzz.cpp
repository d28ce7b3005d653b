// libFuzzer target: Olympus OIF settings (ParseOlympusIni) and the OIF logic shared
// with OIB (ReadOifContent). The input is the settings text, optionally followed by
// "\nFLUORAY-TIFF\n" and the bytes of a TIFF served for every plane file the settings
// can name (channels, planes and time points 1-3).
#include <cstdio>
#include <cstring>

#include "fuzz/fuzz_util.h"
#include "io/oif.h"
#include "io/tiff.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    static const char kMark[] = "\nFLUORAY-TIFF\n";
    const uint8_t *end = data + size;
    const uint8_t *mark = std::search(data, end, kMark, kMark + sizeof(kMark) - 1);
    std::vector<uint8_t> ini(data, mark);
    std::vector<uint8_t> tiff(mark == end ? end : mark + sizeof(kMark) - 1, end);
    std::vector<std::string> names;
    char name[64];
    for (int c = 1; c <= 3; ++c)
        for (int z = 1; z <= 3; ++z)
            for (int t = 1; t <= 3; ++t) {
                std::snprintf(name, sizeof(name), "s_C%03dZ%03dT%03d.tif", c, z, t);
                names.push_back(name);
            }
    try {
        fluoray::IniSections sections = fluoray::ParseOlympusIni(ini);
        auto open = [&](const std::string &n) {
            auto t = std::make_unique<fluoray::OifTiff>();
            t->bytes = tiff;
            t->file = std::make_unique<fluoray::TiffFile>("fuzz.oif.files/" + n, t->bytes.data(),
                                                          t->bytes.size());
            return t;
        };
        fluoray::ReadOifContent("fuzz.oif", "oif", sections, names, open, {});
    } catch (const fluoray::Error &) {
    }
    return 0;
}
