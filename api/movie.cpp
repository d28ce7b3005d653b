#include "api/movie.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <memory>
#include <set>

#include "api/open_scene.h"
#include "core/error.h"
#include "io/frame_pattern.h"
#include "io/video_writer.h"
#include "render/scene_renderer.h"

namespace fluoray {

namespace {

double Seconds(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The distinct time points of planned frames after `i` still to render, soonest first.
std::vector<int> Upcoming(const std::vector<Scene> &plan, const std::vector<bool> &todo, size_t i,
                          size_t limit) {
    std::vector<int> out;
    std::set<int> seen{plan[i].frame};
    for (size_t j = i + 1; j < plan.size() && out.size() < limit; ++j)
        if (todo[j] && seen.insert(plan[j].frame).second) out.push_back(plan[j].frame);
    return out;
}

// Fixes every file's value range from the first planned time point that reads.
void FixMovieRanges(const std::vector<Scene> &plan, LazyProvider &volumes, bool skipBadFrames) {
    for (const std::string &f : volumes.Files()) {
        // Out of core: each time point's range is measured with its bricks.
        if (volumes.Bricked(f)) continue;
        std::string lastError;
        bool fixed = false;
        for (size_t i = 0; i < plan.size() && !fixed; ++i) {
            try {
                FramePtr ref = volumes.Cache(f).Get(plan[i].frame);
                volumes.Dataset(f).FixRange(ref->volumes);
                fixed = true;
            } catch (const Error &e) {
                if (!skipBadFrames) throw;
                lastError = e.what();
            }
        }
        if (!fixed) throw Error("no readable time point in the movie: " + lastError);
    }
}

// One CSV row of the picture's mean colour and Rec. 709 luminance.
std::string BrightnessRow(int frame, int timePoint, const Image &img) {
    double sum[3] = {0, 0, 0};
    for (size_t p = 0; p < img.PixelCount(); ++p)
        for (int c = 0; c < 3; ++c) sum[c] += img.rgba[p * 4 + size_t(c)];
    const double m = double(std::max<size_t>(img.PixelCount(), 1));
    const double r = sum[0] / m, g = sum[1] / m, b = sum[2] / m;
    char line[256];
    std::snprintf(line, sizeof line, "%d,%d,%.6f,%.6f,%.6f,%.6f\n", frame, timePoint,
                  0.2126 * r + 0.7152 * g + 0.0722 * b, r, g, b);
    return line;
}

}  // namespace

std::vector<int> ParseTimePoints(const std::string &text, int timePoints, const std::string &flag) {
    long a = 0, b = 0, step = 1;
    char c1 = 0, c2 = 0, extra = 0;
    int n = std::sscanf(text.c_str(), "%ld%c%ld%c%ld%c", &a, &c1, &b, &c2, &step, &extra);
    if (!((n == 3 && c1 == ':') || (n == 5 && c1 == ':' && c2 == ':')))
        throw Error(flag + ": expected START:END or START:END:STEP, got \"" + text + "\"");
    if (step == 0 || (b - a) / step < 0)
        throw Error(flag + ": STEP " + std::to_string(step) + " does not lead from " +
                    std::to_string(a) + " to " + std::to_string(b));
    for (long t : {a, b})
        if (t < 0 || t >= timePoints)
            throw Error(flag + ": time point " + std::to_string(t) + " is outside 0 to " +
                        std::to_string(timePoints - 1));
    std::vector<int> out;
    for (long t = a; step > 0 ? t <= b : t >= b; t += step) out.push_back(int(t));
    return out;
}

MovieRotation ParseRotation(const std::string &text, const std::string &flag) {
    MovieRotation r;
    const std::string a = text.substr(0, text.find(':'));
    if (a == "x" || a == "X")
        r.axis = 0;
    else if (a == "y" || a == "Y")
        r.axis = 1;
    else if (a == "z" || a == "Z")
        r.axis = 2;
    else
        throw Error(flag + ": expected AXIS:DEGREES with AXIS x, y or z, got \"" + text + "\"");
    if (text.find(':') != std::string::npos) {
        const std::string d = text.substr(text.find(':') + 1);
        char *end = nullptr;
        r.degrees = std::strtod(d.c_str(), &end);
        if (d.empty() || *end || !std::isfinite(r.degrees))
            throw Error(flag + ": DEGREES must be a number, got \"" + d + "\"");
    }
    return r;
}

std::vector<Scene> PlanMovie(const Scene &base, const std::vector<Keyframe> &keys,
                             const MovieSpec &specIn, int timePoints) {
    MovieSpec spec = specIn;
    if (!spec.rotation && !spec.timePoints && keys.empty()) {
        if (timePoints > 1)
            spec.timePoints = ParseTimePoints("0:" + std::to_string(timePoints - 1), timePoints);
        else
            spec.rotation = MovieRotation{};
    }
    const std::vector<int> *seq = spec.timePoints ? &*spec.timePoints : nullptr;
    if (seq && seq->empty()) throw Error("movie: no time points to play");
    int n = spec.frames;
    if (n == 0) {
        if (spec.rotation) n = seq ? int(seq->size()) : 360;
        if (seq) n = std::max(n, int(seq->size()));
        if (!keys.empty()) n = std::max(n, keys.back().frame + 1);
    }
    if (n < 1) throw Error("movie: no frames to make");
    if (spec.rotation && base.camera.lookAt)
        throw Error(
            "--rotate: the scene's camera is a look-at camera; rotation needs its orbit form "
            "(azimuth, elevation, roll)");
    std::vector<Scene> plan(size_t(n), base);
    for (int i = 0; i < n; ++i) {
        Scene &s = plan[size_t(i)];
        if (!keys.empty()) ApplyKeyframeValues(KeyframeValues(keys, i, spec.easing), &s);
        if (spec.rotation) {
            const double a = spec.rotation->degrees * Ease(spec.easing, double(i) / n);
            ViewAngles &v = s.camera.settings.angles;
            const int axis = spec.rotation->axis;
            (axis == 0 ? v.elevation : axis == 1 ? v.azimuth : v.roll) += a;
        }
        if (seq) s.frame = (*seq)[std::min(seq->size() - 1, size_t(double(i) * seq->size() / n))];
        if (s.frame < 0 || s.frame >= timePoints)
            throw Error("movie frame " + std::to_string(i) + ": time point " +
                        std::to_string(s.frame) + " is outside 0 to " +
                        std::to_string(timePoints - 1));
    }
    return plan;
}

int MovieTimePoints(const Scene &scene, VolumeProvider &volumes) {
    int timePoints = 1 << 30;
    for (const std::string &f : SceneFiles(scene))
        timePoints = std::min(timePoints, volumes.Info(f).frames);
    return timePoints == 1 << 30 ? 1 : timePoints;
}

void CheckMovieOutput(const MovieOutput &output) {
    if (IsVideoFile(output.path)) {
        if (output.resume) throw Error("--resume: works with image sequences only");
        return;
    }
    if (!IsImageExtension(output.path))
        throw Error(output.path + ": unknown output type (frame_%04d.png, .tif, .exr, or .mp4)");
    FramePattern pattern(output.path);
    if (output.write.bits == 16 && std::filesystem::path(output.path).extension() == ".exr")
        throw Error("--bits 16: EXR output is always float32");
}

MovieStats WriteMovie(const std::vector<Scene> &plan, LazyProvider &volumes,
                      const MovieOutput &output, const RenderOptions &options,
                      const MovieProgressFn &progress, FrameQueue *queue) {
    const auto start = std::chrono::steady_clock::now();
    CheckMovieOutput(output);
    if (plan.empty()) throw Error("movie: no frames to make");
    const int n = int(plan.size());
    const bool video = IsVideoFile(output.path);
    if (queue && video)
        throw Error(output.path +
                    ": a video is one stream written in order by one process; across ranks "
                    "write an image sequence (frame_%04d.png) and encode it with ffmpeg");
    if (queue && !output.brightnessCsv.empty())
        throw Error("--brightness-csv: written by one process only, not across ranks");
    std::unique_ptr<FramePattern> pattern;
    if (!video) pattern = std::make_unique<FramePattern>(output.path);
    MovieStats stats;
    stats.frames = n;

    // 1. Which frames to write (resume), and the movie-wide value ranges.
    std::vector<bool> todo(size_t(n), true);
    if (output.resume)
        for (int i = 0; i < n; ++i)
            if (std::filesystem::exists(pattern->Name(i))) todo[size_t(i)] = false, ++stats.resumed;
    if (!output.perFrameRange) FixMovieRanges(plan, volumes, output.skipBadFrames);
    {
        std::filesystem::path dir =
            std::filesystem::path(video ? output.path : pattern->Name(0)).parent_path();
        std::error_code ec;
        if (!dir.empty()) std::filesystem::create_directories(dir, ec);
    }

    // 2. The writers.
    std::unique_ptr<VideoWriter> writer;
    if (video)
        writer =
            std::make_unique<VideoWriter>(output.path, plan[0].width, plan[0].height, output.fps);
    std::unique_ptr<std::ofstream> csv;
    if (!output.brightnessCsv.empty()) {
        const bool append = output.resume && std::filesystem::exists(output.brightnessCsv) &&
                            std::filesystem::file_size(output.brightnessCsv) > 0;
        csv = std::make_unique<std::ofstream>(output.brightnessCsv,
                                              append ? std::ios::app : std::ios::trunc);
        if (!*csv) throw FileError(output.brightnessCsv, "cannot write");
        if (!append) *csv << "frame,time_point,mean_luminance,mean_r,mean_g,mean_b\n";
    }

    // 3. The frames this process draws: every frame in order (resumed ones reported as
    // they come), or those the queue hands out of the frames still to write.
    std::vector<int> drawn;
    for (int i = 0; i < n; ++i)
        if (todo[size_t(i)]) drawn.push_back(i);
    int cursor = 0;
    auto nextFrame = [&]() -> int {
        if (!queue) return cursor < n ? cursor++ : -1;
        const int k = queue->Next(int(drawn.size()));
        return k < 0 ? -1 : drawn[size_t(k)];
    };

    // 4. Render and write: frame i renders while frame i − 1 is written on a thread of
    // its own (one write at a time, in frame order, so a video's frames stay in order).
    // A frame counts as written, and is reported, once its write has finished; a write's
    // error surfaces when the next frame waits for it.
    const double readBefore = volumes.GetSeconds();
    WriteOptions writeOptions = output.write;
    writeOptions.fastPng = true;
    MovieProgress report;
    report.frames = n;
    report.resumed = stats.resumed;
    std::future<void> pending;  // the write in flight
    MovieProgress pendingReport;
    bool pendingWrites = false;  // it writes a frame (not only a video's stand-in)
    // Waits for the write in flight and reports its frame; false: the callback said stop.
    auto settle = [&]() -> bool {
        if (!pending.valid()) return true;
        const auto t0 = std::chrono::steady_clock::now();
        pending.get();
        stats.writeWaitSeconds += Seconds(t0);
        if (pendingWrites) ++stats.written;
        if (queue) pendingReport.done = stats.resumed + queue->Finished();
        return !progress || progress(pendingReport);
    };
    auto startWrite = [&](std::function<void()> job, const MovieProgress &r, bool writes) {
        pending = std::async(std::launch::async, [&stats, job = std::move(job)] {
            const auto t0 = std::chrono::steady_clock::now();
            job();
            stats.writeSeconds += Seconds(t0);  // (one write at a time: no race)
        });
        pendingReport = r;
        pendingWrites = writes;
    };
    // The last good picture (or black) stands in for a video frame that cannot be read.
    auto previous = std::make_shared<Image>();
    if (queue && stats.resumed && progress) {
        report.done = stats.resumed;
        report.what = "(exists)";
        if (!progress(report)) stats.stopped = true;
    }
    try {
        for (int i = stats.stopped ? -1 : nextFrame(); i >= 0; i = nextFrame()) {
            report.warning.clear();
            report.done = i + 1;
            if (!todo[size_t(i)]) {
                report.what = "(exists)";
                if (!settle() || (progress && !progress(report))) {
                    stats.stopped = true;
                    break;
                }
                continue;
            }
            const Scene &scene = plan[size_t(i)];
            volumes.ReleaseFrames();
            volumes.SetSchedule(queue ? std::vector<int>{} : Upcoming(plan, todo, size_t(i), 64));
            auto img = std::make_shared<Image>();
            const auto t0 = std::chrono::steady_clock::now();
            bool bad = false;
            try {
                *img = RenderScene(scene, volumes, options);
                stats.renderSeconds += Seconds(t0);
            } catch (const Error &e) {
                const std::string what =
                    std::string(e.what()) + " (movie frame " + std::to_string(i) + ")";
                if (!output.skipBadFrames) throw Error(what);
                report.warning = "skipping frame " + std::to_string(i) + ": " + what;
                ++stats.skipped;
                bad = true;
            }
            report.what = writer ? "time point " + std::to_string(scene.frame) : pattern->Name(i);
            if (!settle()) {  // (this frame is then not written)
                stats.stopped = true;
                break;
            }
            if (bad) {
                if (writer) {
                    const int w = scene.width, h = scene.height;
                    startWrite([&writer, previous, w,
                                h] { writer->Write(previous->width ? *previous : Image(w, h)); },
                               report, false);
                } else {
                    if (queue) report.done = stats.resumed + queue->Finished();
                    if (progress && !progress(report)) {
                        stats.stopped = true;
                        break;
                    }
                }
                continue;
            }
            const std::string name = writer ? std::string() : pattern->Name(i);
            const int timePoint = scene.frame;
            startWrite(
                [&writer, &csv, &writeOptions, previous, img, name, i, timePoint] {
                    if (writer)
                        writer->Write(*img);
                    else
                        WriteImage(name, *img, writeOptions);
                    if (csv) *csv << BrightnessRow(i, timePoint, *img) << std::flush;
                    if (writer) *previous = std::move(*img);
                },
                report, true);
            if (output.stopAfter > 0 && stats.written + 1 >= output.stopAfter) {
                settle();
                stats.stopped = true;
                break;
            }
        }
        if (!settle()) stats.stopped = true;
    } catch (...) {
        if (pending.valid()) pending.wait();  // no write outlives what it refers to
        throw;
    }
    volumes.ReleaseFrames();
    if (writer) writer->Finish();

    // 5. Where the time went. Reading happens inside the render (the provider's Get).
    stats.seconds = Seconds(start);
    stats.readSeconds = volumes.GetSeconds() - readBefore;
    stats.renderSeconds = std::max(0.0, stats.renderSeconds - stats.readSeconds);
    stats.cache = volumes.Stats();
    return stats;
}

}  // namespace fluoray
