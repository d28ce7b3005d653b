#include "cli/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>

namespace fluoray::cli {

Progress::Progress(int total, std::FILE *out)
    : total_(std::max(total, 1)), out_(out), tty_(isatty(fileno(out)) != 0) {
    start_ = lastLine_ = std::chrono::steady_clock::now();
}

std::string Progress::Duration(double s) {
    char buf[32];
    if (!std::isfinite(s) || s < 0) return "?";
    long n = long(std::lround(s));
    if (n < 60)
        std::snprintf(buf, sizeof buf, "%lds", n);
    else if (n < 3600)
        std::snprintf(buf, sizeof buf, "%ldm%02lds", n / 60, n % 60);
    else
        std::snprintf(buf, sizeof buf, "%ldh%02ldm", n / 3600, (n / 60) % 60);
    return buf;
}

void Progress::Update(int done, int skipped, const std::string &what) {
    const auto now = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const int worked = done - skipped;
    const double rate = elapsed > 0.0 && worked > 0 ? worked / elapsed : 0.0;
    const double left = rate > 0.0 ? (total_ - done) / rate : NAN;
    const bool last = done >= total_;
    if (tty_) {
        const int width = 30, filled = int(double(width) * done / total_);
        std::fprintf(out_, "\r[%s%s] %d/%d  %.2f frames/s  %s left  %s\x1b[K",
                     std::string(size_t(filled), '#').c_str(),
                     std::string(size_t(width - filled), '-').c_str(), done, total_, rate,
                     last ? "0s" : Duration(left).c_str(), what.c_str());
        std::fflush(out_);
        printed_ = true;
        return;
    }
    if (!last && printed_ && std::chrono::duration<double>(now - lastLine_).count() < 1.0) return;
    lastLine_ = now;
    printed_ = true;
    std::fprintf(out_, "frame %d/%d  %.2f frames/s  %s left  %s\n", done, total_, rate,
                 last ? "0s" : Duration(left).c_str(), what.c_str());
    std::fflush(out_);
}

void Progress::Finish() {
    if (tty_ && printed_) std::fprintf(out_, "\n");
    printed_ = false;
}

}  // namespace fluoray::cli
