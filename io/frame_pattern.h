// Names of numbered image files: a printf pattern with exactly one integer conversion
// (frame_%04d.png; %d, %4d or %04d; "%%" is a '%'), checked once so that naming a
// frame can never read past its argument.
#pragma once

#include <string>

namespace fluoray {

class FramePattern {
  public:
    // Throws fluoray::Error naming the pattern when it has no or several conversions.
    explicit FramePattern(const std::string &pattern);
    std::string Name(int frame) const;
    const std::string &Pattern() const { return pattern_; }

  private:
    std::string pattern_;
};

}  // namespace fluoray
