// MP4 (and .mov, .mkv) output: raw RGB frames piped to ffmpeg (Debian's ffmpeg package)
// and encoded with H.264, written under a temporary name and renamed when ffmpeg has
// finished, so an interrupted movie never leaves a file that looks whole.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "core/image.h"

namespace fluoray {

// True for a video file name (.mp4, .mov, .mkv; any case).
bool IsVideoFile(const std::string &path);

class VideoWriter {
  public:
    // Throws fluoray::Error naming the file: odd sizes (H.264 needs even ones), no ffmpeg.
    VideoWriter(const std::string &path, int width, int height, double fps);
    ~VideoWriter();
    VideoWriter(const VideoWriter &) = delete;
    VideoWriter &operator=(const VideoWriter &) = delete;

    void Write(const Image &image);  // clamped to 8 bits
    void Finish();                   // waits for ffmpeg, then renames

  private:
    std::string path_, temp_;
    FILE *pipe_ = nullptr;
    std::vector<uint8_t> rgb_;
};

}  // namespace fluoray
