#include "core/text.h"

#include <sys/stat.h>

#include <cctype>
#include <charconv>
#include <cstdio>
#include <limits>

namespace fluoray {

std::string Trim(const std::string &s) {
    size_t a = 0, b = s.size();
    while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
    while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
    return s.substr(a, b - a);
}

std::string Lower(std::string s) {
    for (char &c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

bool ParseDouble(const std::string &str, double *out) {
    std::string s = Trim(str);
    if (s.empty()) return false;
    std::string l = Lower(s);
    if (l == "nan") {
        *out = std::numeric_limits<double>::quiet_NaN();
        return true;
    }
    const char *b = s.data(), *e = s.data() + s.size();
    if (*b == '+') ++b;
    auto r = std::from_chars(b, e, *out);
    return r.ec == std::errc() && r.ptr == e;
}

bool ParseInt64(const std::string &str, int64_t *out) {
    std::string s = Trim(str);
    if (s.empty()) return false;
    const char *b = s.data(), *e = s.data() + s.size();
    if (*b == '+') ++b;
    auto r = std::from_chars(b, e, *out);
    return r.ec == std::errc() && r.ptr == e;
}

std::string FormatDouble(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.10g", v);
    return buf;
}

std::string DirName(const std::string &path) {
    size_t p = path.find_last_of('/');
    return p == std::string::npos ? std::string() : path.substr(0, p + 1);
}

std::string BaseName(const std::string &path) {
    size_t p = path.find_last_of('/');
    return p == std::string::npos ? path : path.substr(p + 1);
}

bool FileExists(const std::string &path) {
    struct stat st;
    return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

bool ToMicrons(const std::string &unitIn, double *scale) {
    std::string u = Lower(Trim(unitIn));
    if (u.size() >= 2 && u.front() == '"' && u.back() == '"') u = u.substr(1, u.size() - 2);
    if (u == "um" || u == "micron" || u == "microns" || u == "micrometer" || u == "micrometre" ||
        u == "\xc2\xb5m" || u == "\xce\xbcm" || u == "\xb5m")
        *scale = 1.0;
    else if (u == "nm" || u == "nanometer" || u == "nanometre")
        *scale = 1e-3;
    else if (u == "mm" || u == "millimeter" || u == "millimetre")
        *scale = 1e3;
    else if (u == "cm")
        *scale = 1e4;
    else if (u == "m" || u == "meter" || u == "metre")
        *scale = 1e6;
    else if (u == "pm")
        *scale = 1e-6;
    else if (u == "a" || u == "\xc3\x85" || u == "angstrom")
        *scale = 1e-4;
    else
        return false;
    return true;
}

namespace {
bool TextIsDigit(char c) {
    return c >= '0' && c <= '9';
}
}  // namespace

bool NaturalLess(const std::string &a, const std::string &b) {
    size_t i = 0, j = 0;
    while (i < a.size() && j < b.size()) {
        if (TextIsDigit(a[i]) && TextIsDigit(b[j])) {
            // Compare digit runs by value: skip leading zeros, then by length, then digits.
            size_t ia = i, jb = j;
            while (ia < a.size() && a[ia] == '0') ++ia;
            while (jb < b.size() && b[jb] == '0') ++jb;
            size_t ea = ia, eb = jb;
            while (ea < a.size() && TextIsDigit(a[ea])) ++ea;
            while (eb < b.size() && TextIsDigit(b[eb])) ++eb;
            if (ea - ia != eb - jb) return ea - ia < eb - jb;
            const int c = a.compare(ia, ea - ia, b, jb, eb - jb);
            if (c != 0) return c < 0;
            // Equal values: fewer leading zeros first, so the order is total.
            if (ia - i != jb - j) return ia - i < jb - j;
            i = ea, j = eb;
        } else {
            if (a[i] != b[j]) return (unsigned char)a[i] < (unsigned char)b[j];
            ++i, ++j;
        }
    }
    return a.size() - i < b.size() - j;
}

}  // namespace fluoray
