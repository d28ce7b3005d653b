// Line-oriented text of the mesh formats (OBJ, MTL, ascii PLY and STL): lines without
// their '#' comments, and a cursor over a line's whitespace-separated tokens whose
// errors read "FILE:LINE: what is wrong".
#pragma once

#include <charconv>
#include <cmath>
#include <string>
#include <string_view>

#include "core/error.h"

namespace fluoray {

// One line of a text format, split into whitespace-separated tokens on demand.
class LineCursor {
  public:
    LineCursor(std::string_view line, const std::string &file, size_t lineNo)
        : s_(line), file_(file), lineNo_(lineNo) {}

    [[noreturn]] void Fail(const std::string &what) const {
        throw Error(file_ + ":" + std::to_string(lineNo_) + ": " + what);
    }
    bool AtEnd() {
        Skip();
        return pos_ >= s_.size();
    }
    std::string_view Token() {
        Skip();
        size_t b = pos_;
        while (pos_ < s_.size() && s_[pos_] != ' ' && s_[pos_] != '\t' && s_[pos_] != '\r') ++pos_;
        return s_.substr(b, pos_ - b);
    }
    std::string_view Rest() {
        Skip();
        std::string_view r = s_.substr(pos_);
        while (!r.empty() && (r.back() == ' ' || r.back() == '\t' || r.back() == '\r'))
            r.remove_suffix(1);
        pos_ = s_.size();
        return r;
    }
    float Float(const char *what) {
        std::string_view t = Token();
        if (t.empty()) Fail(std::string("missing ") + what);
        return ParseFloat(t, what);
    }
    float ParseFloat(std::string_view t, const char *what) const {
        float v = 0.0f;
        const char *b = t.data(), *e = t.data() + t.size();
        if (b != e && *b == '+') ++b;
        auto r = std::from_chars(b, e, v);
        if (r.ec != std::errc() || r.ptr != e || !std::isfinite(v))
            Fail(std::string(what) + ": \"" + std::string(t) + "\" is not a finite number");
        return v;
    }

  private:
    void Skip() {
        while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\t' || s_[pos_] == '\r'))
            ++pos_;
    }
    std::string_view s_;
    size_t pos_ = 0;
    const std::string &file_;
    size_t lineNo_;
};

// Calls body(line, lineNo) for every line, without the comment after '#'.
template <typename F>
void ForEachLine(const std::string &text, F body) {
    size_t lineNo = 0, b = 0;
    while (b < text.size()) {
        size_t e = text.find('\n', b);
        if (e == std::string::npos) e = text.size();
        ++lineNo;
        std::string_view line(text.data() + b, e - b);
        size_t hash = line.find('#');
        if (hash != std::string_view::npos) line = line.substr(0, hash);
        body(line, lineNo);
        b = e + 1;
    }
}

}  // namespace fluoray
