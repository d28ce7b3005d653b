// Calibration rules shared by the TIFF stack reader (tiff_stack.cpp) and the per-time-
// point reader of 4D hyperstacks (tiff_frames.cpp), so both read the same spacing and
// the same 16-bit maximum. Internal to io/.
#pragma once

#include <cmath>
#include <map>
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

// The 16-bit maximum an ImageJ description states (Volume::headerMax, headerMaxHolds).
// FluoRender 2.26 (TIFReader) reads max= only from a hyperstack, a description with
// hyperstack=true or a frames= line, as the digits that start the value (47602.0 →
// 47602), and then keeps it as the maximum even where the data exceed it. Other stacks'
// max= is kept as a maximum the data may exceed, as every other header's.
struct ImageJMaximum {
    float value = 0.0f;  // 0 = none
    bool holds = false;
};
inline ImageJMaximum ImageJMaximumOf(const std::map<std::string, std::string> &values, double max) {
    ImageJMaximum m;
    if (!(max >= 1.0 && max <= 65535.0)) return m;
    auto h = values.find("hyperstack");
    m.holds = (h != values.end() && h->second == "true") || values.count("frames") != 0;
    m.value = float(m.holds ? std::floor(max) : max);
    return m;
}

}  // namespace fluoray
