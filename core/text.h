// Small text helpers for header parsers and command lines: trimming, case, whole-string
// numbers, natural order, paths, and length units.
#pragma once

#include <cstdint>
#include <string>

namespace fluoray {

std::string Trim(const std::string &s);
std::string Lower(std::string s);
// Parses a whole string as a number; false when it is not one.
bool ParseDouble(const std::string &s, double *out);
bool ParseInt64(const std::string &s, int64_t *out);
std::string FormatDouble(double v);
// Directory part of a path ("a/b/c.nhdr" → "a/b/", "c" → "").
std::string DirName(const std::string &path);
std::string BaseName(const std::string &path);
bool FileExists(const std::string &path);
// Natural order of names: digit runs compare as numbers, the rest byte by byte
// ("slice2" before "slice10", "series 2" before "series 10").
bool NaturalLess(const std::string &a, const std::string &b);
// Converts a length in `unit` to microns; false when the unit is unknown.
bool ToMicrons(const std::string &unit, double *scale);

}  // namespace fluoray
