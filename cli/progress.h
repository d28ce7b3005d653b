// Progress of a long command (a movie's frames): on a terminal, one line redrawn in
// place with a bar, frames/s and the time left; otherwise plain lines, at most one a
// second (and the last), so logs stay readable.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

namespace fluoray::cli {

class Progress {
  public:
    // total: the units of work; out: where to write (a terminal or not).
    Progress(int total, std::FILE *out = stderr);
    // `done` units finished (of which `skipped` cost nothing, e.g. resumed frames: they
    // do not count towards the rate); `what` names the last one.
    void Update(int done, int skipped, const std::string &what);
    // Ends the terminal line.
    void Finish();

    static std::string Duration(double seconds);  // "42s", "3m05s", "1h02m"

  private:
    int total_;
    std::FILE *out_;
    bool tty_;
    std::chrono::steady_clock::time_point start_, lastLine_;
    bool printed_ = false;
};

}  // namespace fluoray::cli
