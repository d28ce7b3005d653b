#include "cli/read_flags.h"

#include <cmath>

#include "core/error.h"
#include "core/text.h"

namespace fluoray::cli {

void AddReadFlags(CLI::App *cmd, ReadFlags &flags) {
    cmd->add_option("--series", flags.series,
                    "Image of a multi-series file (LIF image, CZI scene): index or name");
    cmd->add_option("--spacing", flags.spacing,
                    "X,Y,Z voxel size in microns for data that state none (slice folders)");
    cmd->add_option("--level", flags.level,
                    "Resolution level of an OME-Zarr or Imaris file (0 = finest); default: "
                    "the level whose voxels are about one pixel")
        ->check(CLI::Range(0, 63));
}

ReadOptions ReadOptionsFromFlags(const ReadFlags &flags) {
    ReadOptions o;
    o.level = flags.level;
    try {
        SelectSeries(flags.series, &o);
    } catch (const Error &e) {
        throw Error(std::string("--") + e.what());
    }
    if (!flags.spacing.empty()) {
        double v[3] = {0, 0, 0};
        size_t start = 0;
        for (int a = 0; a < 3; ++a) {
            const size_t comma = flags.spacing.find(',', start);
            const std::string part = flags.spacing.substr(
                start, comma == std::string::npos ? std::string::npos : comma - start);
            if (!ParseDouble(part, &v[a]) || !(v[a] > 0.0) || !std::isfinite(v[a]) ||
                (a < 2) == (comma == std::string::npos))
                throw Error("--spacing: expected X,Y,Z (three positive numbers), got \"" +
                            flags.spacing + "\"");
            start = comma + 1;
        }
        o.spacing = {v[0], v[1], v[2]};
    }
    return o;
}

}  // namespace fluoray::cli
