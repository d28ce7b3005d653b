// Calibration rules shared by the TIFF stack reader (tiff_stack.cpp) and the per-time-
// point reader of 4D hyperstacks (tiff_frames.cpp), so both read the same spacing.
// Internal to io/.
#pragma once

#include <cmath>
#include <string>

namespace fluoray {

// micron, µm (UTF-8, Latin-1 or ImageJ's "\u00B5m" escape), μm (Greek mu), um → "um".
inline std::string NormalizeUnit(const std::string &unit) {
    static const char *microns[] = {"micron", "microns",  "um",        "\xC2\xB5m",
                                    "\xB5m",  "\\u00B5m", "\xCE\xBCm", "\\u03BCm"};
    for (const char *m : microns)
        if (unit == m) return "um";
    return unit;
}

// A resolution that carries a calibration: positive, finite and not the 1/1 placeholder.
inline bool Calibrated(double resolution) {
    return std::isfinite(resolution) && resolution > 0.0 && resolution != 1.0;
}

}  // namespace fluoray
