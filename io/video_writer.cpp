#include "io/video_writer.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "core/error.h"
#include "core/text.h"

namespace fluoray {

namespace {

bool FindFfmpeg() {
    const char *path = std::getenv("PATH");
    std::stringstream dirs(path ? path : "/usr/bin:/bin");
    std::string dir;
    while (std::getline(dirs, dir, ':'))
        if (!dir.empty() && access((dir + "/ffmpeg").c_str(), X_OK) == 0) return true;
    return false;
}

std::string Quote(const std::string &s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

}  // namespace

bool IsVideoFile(const std::string &path) {
    const std::string ext = Lower(std::filesystem::path(path).extension().string());
    return ext == ".mp4" || ext == ".mov" || ext == ".mkv";
}

VideoWriter::VideoWriter(const std::string &path, int width, int height, double fps) : path_(path) {
    if (width % 2 || height % 2)
        throw Error(path + ": H.264 needs an even width and height, the movie is " +
                    std::to_string(width) + "x" + std::to_string(height) + " (use --size)");
    if (!FindFfmpeg())
        throw Error(path +
                    ": writing video needs ffmpeg, which is not on the PATH "
                    "(install Debian's ffmpeg package, or write an image "
                    "sequence such as frame_%04d.png)");
    std::filesystem::path p(path);
    temp_ =
        (p.parent_path() / ("." + p.stem().string() + ".part" + p.extension().string())).string();
    char size[64], rate[64];
    std::snprintf(size, sizeof size, "%dx%d", width, height);
    std::snprintf(rate, sizeof rate, "%g", fps);
    std::string cmd = "ffmpeg -hide_banner -loglevel error -y -f rawvideo -pix_fmt rgb24 -s " +
                      std::string(size) + " -r " + rate + " -i - -c:v libx264 -pix_fmt yuv420p " +
                      Quote(temp_);
    std::signal(SIGPIPE, SIG_IGN);  // a dead ffmpeg is an error from fwrite, not a kill
    pipe_ = popen(cmd.c_str(), "w");
    if (!pipe_) throw Error(path + ": cannot start ffmpeg");
    rgb_.resize(size_t(width) * size_t(height) * 3);
}

VideoWriter::~VideoWriter() {
    if (pipe_) pclose(pipe_);
}

void VideoWriter::Write(const Image &img) {
    for (size_t i = 0; i < img.PixelCount(); ++i)
        for (int c = 0; c < 3; ++c) {
            float v = img.rgba[i * 4 + size_t(c)];
            rgb_[i * 3 + size_t(c)] = !(v > 0.0f) ? 0
                                      : v >= 1.0f ? 255
                                                  : uint8_t(std::lround(v * 255.0f));
        }
    if (std::fwrite(rgb_.data(), 1, rgb_.size(), pipe_) != rgb_.size())
        throw Error(path_ + ": ffmpeg stopped taking frames (see its message above)");
}
void VideoWriter::Finish() {
    int status = pclose(pipe_);
    pipe_ = nullptr;
    if (status != 0)
        throw Error(path_ + ": ffmpeg failed (exit status " + std::to_string(status) + ")");
    std::error_code ec;
    std::filesystem::rename(temp_, path_, ec);
    if (ec) throw Error(path_ + ": cannot rename " + temp_ + ": " + ec.message());
}

}  // namespace fluoray
