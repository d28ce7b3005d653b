// fluoray movie INPUT -o OUT [options]: a rotation, a time-lapse, both at once, or key
// frames from the scene file (spec section 8), written as a numbered image sequence or an
// MP4 through ffmpeg.
//
// The plan, stated once:
// - N movie frames: --frames, else 360 for a rotation alone, else the number of time
//   points (--time), else the last key frame + 1 (the largest of those that apply).
// - Frame i turns the camera by DEGREES · E(i / N) about the --rotate axis (y: azimuth,
//   x: elevation, z: roll) on top of the scene's (or the key frames') camera, E being
//   --easing; i / N, not i / (N − 1), so a 360° turn loops without a repeated frame.
// - Frame i shows time point seq[floor(i · M / N)] of the M time points of --time.
// - Time-point parameters are fixed for the whole movie: the transfer function and tone
//   map come from the scene, and u16 maxima / f32 ranges from the movie's first time
//   point (io/lazy_dataset.h FixRange), unless --per-frame-range.
// Every frame is written whole under a temporary name and renamed (io/image_io.h), so
// Ctrl-C, which stops the loop after the current frame, leaves only whole frames, and
// --resume skips frames already on disk.
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "cli/command.h"
#include "cli/lazy_provider.h"
#include "cli/progress.h"
#include "cli/render_options.h"
#include "core/error.h"
#include "core/parallel.h"
#include "io/image_io.h"
#include "io/keyframes.h"
#include "io/scene_file.h"

namespace fluoray::cli {

namespace {

volatile std::sig_atomic_t gInterrupted = 0;

void OnInterrupt(int) {
    gInterrupted = 1;
}  // SA_RESETHAND: a second Ctrl-C kills

struct MovieOptions {
    std::string rotate;
    int frames = 0;
    std::string easing = "linear";
    std::string time;
    double fps = 30.0;
    bool resume = false;
    double cacheMb = -1.0;
    bool skipBadFrames = false;
    std::string brightnessCsv;
    bool perFrameRange = false;
    bool noReadAhead = false;
    int stopAfter = 0;
};

double Seconds(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::string Lower(std::string s) {
    for (char &c : s) c = char(std::tolower((unsigned char)c));
    return s;
}

bool IsVideo(const std::string &path) {
    std::string ext = Lower(std::filesystem::path(path).extension().string());
    return ext == ".mp4" || ext == ".mov" || ext == ".mkv";
}

// A printf pattern with exactly one integer conversion (%d, %4d, %04d); "%%" is a '%'.
class FramePattern {
  public:
    explicit FramePattern(const std::string &pattern) : pattern_(pattern) {
        int conversions = 0;
        for (size_t i = 0; i < pattern.size(); ++i) {
            if (pattern[i] != '%') continue;
            if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
                ++i;
                continue;
            }
            size_t j = i + 1;
            while (j < pattern.size() && std::isdigit((unsigned char)pattern[j])) ++j;
            if (j >= pattern.size() || pattern[j] != 'd' || j - i > 4)
                throw Error(pattern + ": -o: only %d, %4d or %04d-style numbers are allowed");
            ++conversions;
            i = j;
        }
        if (conversions != 1)
            throw Error(pattern +
                        ": -o: an image sequence needs one frame number, e.g. "
                        "frame_%04d.png");
    }
    std::string Name(int i) const {
        char buf[4096];
        // The pattern was checked above: one integer conversion, nothing else.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wformat-nonliteral"
        int n = std::snprintf(buf, sizeof buf, pattern_.c_str(), i);
#pragma GCC diagnostic pop
        if (n < 0 || size_t(n) >= sizeof buf) throw Error(pattern_ + ": -o: name too long");
        return buf;
    }

  private:
    std::string pattern_;
};

// Raw RGB frames piped to ffmpeg (Debian's ffmpeg package), written under a temporary
// name and renamed when ffmpeg has finished.
class VideoWriter {
  public:
    VideoWriter(const std::string &path, int width, int height, double fps) : path_(path) {
        if (width % 2 || height % 2)
            throw Error(path + ": H.264 needs an even width and height, the movie is " +
                        std::to_string(width) + "x" + std::to_string(height) + " (use --size)");
        if (!FindFfmpeg())
            throw Error(path +
                        ": writing video needs ffmpeg, which is not on the PATH "
                        "(install Debian's ffmpeg package, or write an image "
                        "sequence such as frame_%04d.png)");
        std::filesystem::path p(path);
        temp_ = (p.parent_path() / ("." + p.stem().string() + ".part" + p.extension().string()))
                    .string();
        char size[64], rate[64];
        std::snprintf(size, sizeof size, "%dx%d", width, height);
        std::snprintf(rate, sizeof rate, "%g", fps);
        std::string cmd = "ffmpeg -hide_banner -loglevel error -y -f rawvideo -pix_fmt rgb24 -s " +
                          std::string(size) + " -r " + rate +
                          " -i - -c:v libx264 -pix_fmt yuv420p " + Quote(temp_);
        std::signal(SIGPIPE, SIG_IGN);  // a dead ffmpeg is an error from fwrite, not a kill
        pipe_ = popen(cmd.c_str(), "w");
        if (!pipe_) throw Error(path + ": cannot start ffmpeg");
        rgb_.resize(size_t(width) * size_t(height) * 3);
    }
    ~VideoWriter() {
        if (pipe_) pclose(pipe_);
    }
    void Write(const Image &img) {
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
    void Finish() {
        int status = pclose(pipe_);
        pipe_ = nullptr;
        if (status != 0)
            throw Error(path_ + ": ffmpeg failed (exit status " + std::to_string(status) + ")");
        std::error_code ec;
        std::filesystem::rename(temp_, path_, ec);
        if (ec) throw Error(path_ + ": cannot rename " + temp_ + ": " + ec.message());
    }

  private:
    static bool FindFfmpeg() {
        const char *path = std::getenv("PATH");
        std::stringstream dirs(path ? path : "/usr/bin:/bin");
        std::string dir;
        while (std::getline(dirs, dir, ':'))
            if (!dir.empty() && access((dir + "/ffmpeg").c_str(), X_OK) == 0) return true;
        return false;
    }
    static std::string Quote(const std::string &s) {
        std::string q = "'";
        for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
        return q + "'";
    }
    std::string path_, temp_;
    FILE *pipe_ = nullptr;
    std::vector<uint8_t> rgb_;
};

// "START:END[:STEP]" → the time points, END included.
std::vector<int> ParseTime(const std::string &text, int frames) {
    long a = 0, b = 0, step = 1;
    char c1 = 0, c2 = 0, extra = 0;
    int n = std::sscanf(text.c_str(), "%ld%c%ld%c%ld%c", &a, &c1, &b, &c2, &step, &extra);
    if (!((n == 3 && c1 == ':') || (n == 5 && c1 == ':' && c2 == ':')))
        throw Error("--time: expected START:END or START:END:STEP, got \"" + text + "\"");
    if (step == 0 || (b - a) / step < 0)
        throw Error("--time: STEP " + std::to_string(step) + " does not lead from " +
                    std::to_string(a) + " to " + std::to_string(b));
    for (long t : {a, b})
        if (t < 0 || t >= frames)
            throw Error("--time: time point " + std::to_string(t) + " is outside 0 to " +
                        std::to_string(frames - 1));
    std::vector<int> out;
    for (long t = a; step > 0 ? t <= b : t >= b; t += step) out.push_back(int(t));
    return out;
}

// "AXIS[:DEGREES]" → axis index (0 x, 1 y, 2 z) and degrees.
void ParseRotate(const std::string &text, int *axis, double *degrees) {
    std::string a = text.substr(0, text.find(':'));
    if (a == "x" || a == "X")
        *axis = 0;
    else if (a == "y" || a == "Y")
        *axis = 1;
    else if (a == "z" || a == "Z")
        *axis = 2;
    else
        throw Error("--rotate: expected AXIS:DEGREES with AXIS x, y or z, got \"" + text + "\"");
    *degrees = 360.0;
    if (text.find(':') != std::string::npos) {
        std::string d = text.substr(text.find(':') + 1);
        char *end = nullptr;
        *degrees = std::strtod(d.c_str(), &end);
        if (d.empty() || *end || !std::isfinite(*degrees))
            throw Error("--rotate: DEGREES must be a number, got \"" + d + "\"");
    }
}

void CollectFiles(const Scene &scene, std::vector<std::string> *files) {
    for (const Group &g : scene.layers)
        for (const Channel &c : g.channels)
            if (std::find(files->begin(), files->end(), c.source.file) == files->end())
                files->push_back(c.source.file);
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

}  // namespace

void AddMovieCommand(CLI::App &app) {
    auto opt = std::make_shared<RenderOptions>();
    auto mo = std::make_shared<MovieOptions>();
    auto input = std::make_shared<std::string>();
    CLI::App *cmd = app.add_subcommand(
        "movie",
        "Export a rotation, a time-lapse or a key-framed movie of a data file, series "
        "or scene file (.json) as numbered images or an MP4 (ffmpeg)");
    cmd->add_option("INPUT", *input,
                    "Data file, a file of a series (name_T001.tif), or scene .json")
        ->required();
    cmd->add_option("-o,--output", opt->output,
                    "frame_%04d.png / .tif (--bits 16 or 32) / .exr sequence, or OUT.mp4 (ffmpeg)")
        ->required();
    cmd->add_option("--rotate", mo->rotate, "Turn about AXIS by DEGREES over the movie (x, y, z)")
        ->expected(0, 1)
        ->default_str("y:360");
    cmd->add_option("--frames", mo->frames, "Movie frames (default 360 for a rotation)")
        ->check(CLI::Range(1, 1 << 20));
    cmd->add_option("--easing", mo->easing, "Rotation and key-frame easing: linear or smoothstep")
        ->check(CLI::IsMember({"linear", "smoothstep"}));
    cmd->add_option("--time", mo->time, "Time points START:END[:STEP] (END included)");
    cmd->add_option("--fps", mo->fps, "Frames per second of an MP4")
        ->check(CLI::Range(0.1, 1000.0));
    cmd->add_flag("--resume", mo->resume, "Skip frames whose files already exist");
    cmd->add_option("--cache-mb", mo->cacheMb,
                    "Frame cache budget in MiB (default: a quarter of the available memory)");
    cmd->add_flag("--skip-bad-frames", mo->skipBadFrames,
                  "Warn about unreadable time points and go on with the rest");
    cmd->add_option("--brightness-csv", mo->brightnessCsv,
                    "Write the mean output brightness of every frame to this CSV file");
    cmd->add_flag("--per-frame-range", mo->perFrameRange,
                  "Normalise each time point by its own maximum (default: the first one's)");
    cmd->add_flag("--no-read-ahead", mo->noReadAhead, "Read each time point only when rendered");
    cmd->add_option("--stop-after", mo->stopAfter,
                    "Stop after writing this many frames, as Ctrl-C would (then --resume)")
        ->check(CLI::Range(1, 1 << 30));
    AddRenderOptions(cmd, *opt, /*withOutput=*/false);

    cmd->callback([opt, mo, input, cmd] {
        const auto startAll = std::chrono::steady_clock::now();
        SetThreadCount(opt->threads);
        const bool video = IsVideo(opt->output);
        if (!video && !IsImageExtension(opt->output))
            throw Error(opt->output +
                        ": unknown output type (frame_%04d.png, .tif, .exr, or .mp4)");
        std::unique_ptr<FramePattern> pattern;
        if (!video) pattern = std::make_unique<FramePattern>(opt->output);
        if (video && mo->resume) throw Error("--resume: works with image sequences only");
        if (!video) CheckOutput(*opt);
        Easing easing = Easing::Linear;
        ParseEasing(mo->easing, &easing);
        const uint64_t budget =
            mo->cacheMb >= 0.0 ? uint64_t(mo->cacheMb * 1048576.0) : DefaultCacheBytes();
        LazyProvider provider(budget, !mo->noReadAhead);

        // 1. The base scene and its key frames.
        Scene base;
        std::vector<Keyframe> keys;
        const std::string ext = Lower(std::filesystem::path(*input).extension().string());
        if (ext == ".json") {
            std::ifstream in(*input, std::ios::binary);
            if (!in) throw FileError(*input, "cannot open scene file");
            std::stringstream ss;
            ss << in.rdbuf();
            keys = ParseKeyframes(ss.str(), *input);
            std::string dir = std::filesystem::path(*input).parent_path().string();
            base = ParseScene(WithoutKeyframes(ss.str(), *input), *input, dir.empty() ? "." : dir);
            if (cmd->count("--size")) ParseSize(opt->size, &base.width, &base.height);
            if (cmd->count("--frame")) base.frame = opt->frame;
            std::vector<std::string> files;
            CollectFiles(base, &files);
            provider.Open(files);
        } else {
            provider.Open({*input});
            Dataset shell;  // SceneFromOptions needs the header only
            shell.info = provider.Dataset(*input).Info();
            base = SceneFromOptions({*input}, {&shell}, *opt);
        }
        int timePoints = 1 << 30;
        for (const std::string &f : provider.Files())
            timePoints = std::min(timePoints, provider.Dataset(f).Frames());

        // 2. The plan (see the file comment).
        const bool rotating = cmd->count("--rotate") > 0;
        bool timing = !mo->time.empty();
        if (!rotating && !timing && keys.empty()) {
            if (timePoints > 1)
                timing = true;  // a time series plays its time points
            else
                mo->rotate = "y:360";  // a still volume turns
        }
        std::vector<int> seq;
        if (timing)
            seq = mo->time.empty() ? ParseTime("0:" + std::to_string(timePoints - 1), timePoints)
                                   : ParseTime(mo->time, timePoints);
        const bool turning = !mo->rotate.empty() || rotating;
        int axis = 1;
        double degrees = 360.0;
        if (turning) ParseRotate(mo->rotate.empty() ? "y:360" : mo->rotate, &axis, &degrees);
        int n = mo->frames;
        if (n == 0) {
            if (turning) n = timing ? int(seq.size()) : 360;
            if (timing) n = std::max(n, int(seq.size()));
            if (!keys.empty()) n = std::max(n, keys.back().frame + 1);
        }
        if (turning && base.camera.lookAt)
            throw Error(
                "--rotate: the scene's camera is a look-at camera; rotation needs its "
                "orbit form (azimuth, elevation, roll)");
        std::vector<Scene> plan(size_t(n), base);
        for (int i = 0; i < n; ++i) {
            Scene &s = plan[size_t(i)];
            if (!keys.empty()) ApplyKeyframeValues(KeyframeValues(keys, i, easing), &s);
            if (turning) {
                double a = degrees * Ease(easing, double(i) / n);
                ViewAngles &v = s.camera.settings.angles;
                (axis == 0 ? v.elevation : axis == 1 ? v.azimuth : v.roll) += a;
            }
            if (timing) s.frame = seq[std::min(seq.size() - 1, size_t(double(i) * seq.size() / n))];
            if (s.frame < 0 || s.frame >= timePoints)
                throw Error("movie frame " + std::to_string(i) + ": time point " +
                            std::to_string(s.frame) + " is outside 0 to " +
                            std::to_string(timePoints - 1));
        }

        // 3. Which frames to write (--resume), and the movie-wide value ranges.
        std::vector<bool> todo(size_t(n), true);
        int resumed = 0;
        if (mo->resume)
            for (int i = 0; i < n; ++i)
                if (std::filesystem::exists(pattern->Name(i))) todo[size_t(i)] = false, ++resumed;
        if (!mo->perFrameRange) {
            for (const std::string &f : provider.Files()) {
                std::string lastError;
                bool fixed = false;
                for (int i = 0; i < n && !fixed; ++i) {
                    try {
                        FramePtr ref = provider.Cache(f).Get(plan[size_t(i)].frame);
                        provider.Dataset(f).FixRange(ref->volumes);
                        fixed = true;
                    } catch (const Error &e) {
                        if (!mo->skipBadFrames) throw;
                        lastError = e.what();
                    }
                }
                if (!fixed) throw Error("no readable time point in the movie: " + lastError);
            }
        }
        {
            std::filesystem::path dir =
                std::filesystem::path(video ? opt->output : pattern->Name(0)).parent_path();
            std::error_code ec;
            if (!dir.empty()) std::filesystem::create_directories(dir, ec);
        }

        // 4. Render and write, frame by frame.
        std::unique_ptr<VideoWriter> writer;
        if (video)
            writer = std::make_unique<VideoWriter>(opt->output, base.width, base.height, mo->fps);
        std::unique_ptr<std::ofstream> csv;
        if (!mo->brightnessCsv.empty()) {
            bool append = mo->resume && std::filesystem::exists(mo->brightnessCsv) &&
                          std::filesystem::file_size(mo->brightnessCsv) > 0;
            csv = std::make_unique<std::ofstream>(mo->brightnessCsv,
                                                  append ? std::ios::app : std::ios::trunc);
            if (!*csv) throw FileError(mo->brightnessCsv, "cannot write");
            if (!append) *csv << "frame,time_point,mean_luminance,mean_r,mean_g,mean_b\n";
        }
        struct sigaction action {
        }, previous{};
        action.sa_handler = OnInterrupt;
        action.sa_flags = SA_RESETHAND;
        sigemptyset(&action.sa_mask);
        gInterrupted = 0;
        sigaction(SIGINT, &action, &previous);

        WriteOptions wo;
        wo.bits = opt->bits;
        Progress progress(n);
        Image previousImage;
        int written = 0, bad = 0;
        double renderSeconds = 0.0, writeSeconds = 0.0;
        bool limited = false;
        const double getBefore = provider.GetSeconds();
        try {
            for (int i = 0; i < n && !gInterrupted; ++i) {
                if (!todo[size_t(i)]) {
                    progress.Update(i + 1, resumed, "(exists)");
                    continue;
                }
                const Scene &scene = plan[size_t(i)];
                provider.ReleaseFrames();
                provider.SetSchedule(Upcoming(plan, todo, size_t(i), 64));
                Image img;
                auto t0 = std::chrono::steady_clock::now();
                try {
                    Scene chosen = scene;
                    chosen.referenceEngine = opt->engine == "reference";
                    img = RenderScene(chosen, provider);
                } catch (const Error &e) {
                    std::string what =
                        std::string(e.what()) + " (movie frame " + std::to_string(i) + ")";
                    if (!mo->skipBadFrames) throw Error(what);
                    progress.Finish();
                    std::fprintf(stderr, "fluoray: skipping frame %d: %s\n", i, what.c_str());
                    ++bad;
                    // A video keeps its timing: the last good picture (or black) stands in.
                    if (writer)
                        writer->Write(previousImage.width ? previousImage
                                                          : Image(base.width, base.height));
                    continue;
                }
                renderSeconds += Seconds(t0);
                auto t1 = std::chrono::steady_clock::now();
                if (writer)
                    writer->Write(img);
                else
                    WriteImage(pattern->Name(i), img, wo);
                writeSeconds += Seconds(t1);
                if (csv) {
                    double sum[3] = {0, 0, 0};
                    for (size_t p = 0; p < img.PixelCount(); ++p)
                        for (int c = 0; c < 3; ++c) sum[c] += img.rgba[p * 4 + size_t(c)];
                    const double m = double(std::max<size_t>(img.PixelCount(), 1));
                    double r = sum[0] / m, g = sum[1] / m, b = sum[2] / m;
                    char line[256];
                    std::snprintf(line, sizeof line, "%d,%d,%.6f,%.6f,%.6f,%.6f\n", i, scene.frame,
                                  0.2126 * r + 0.7152 * g + 0.0722 * b, r, g, b);
                    *csv << line << std::flush;
                }
                if (writer) previousImage = std::move(img);
                ++written;
                progress.Update(
                    i + 1, resumed,
                    writer ? "time point " + std::to_string(scene.frame) : pattern->Name(i));
                if (mo->stopAfter > 0 && written >= mo->stopAfter) {
                    limited = true;
                    break;
                }
            }
        } catch (...) {
            sigaction(SIGINT, &previous, nullptr);
            progress.Finish();
            throw;
        }
        sigaction(SIGINT, &previous, nullptr);
        progress.Finish();
        provider.ReleaseFrames();
        if (writer) writer->Finish();

        // 5. What happened: rate, where the time went, the cache.
        const double total = Seconds(startAll);
        const double reading = provider.GetSeconds() - getBefore;
        const double rendering = std::max(0.0, renderSeconds - reading);
        const FrameCacheStats st = provider.Stats();
        auto share = [&](double s) { return total > 0 ? 100.0 * s / total : 0.0; };
        std::printf(
            "wrote %d frame%s to %s in %s (%.2f frames/s); waiting for data %.0f%%, rendering "
            "%.0f%%, writing %.0f%%; cache: %llu hits, %llu misses, %llu read ahead (%llu used), "
            "peak %.1f of %.1f MiB\n",
            written, written == 1 ? "" : "s", opt->output.c_str(),
            Progress::Duration(total).c_str(), total > 0 ? written / total : 0.0, share(reading),
            share(rendering), share(writeSeconds), (unsigned long long)st.hits,
            (unsigned long long)st.misses, (unsigned long long)st.readAheadLoads,
            (unsigned long long)st.readAheadUsed, st.peakBytes / 1048576.0,
            st.budgetBytes / 1048576.0);
        if (resumed)
            std::printf("%d frame%s already on disk (--resume)\n", resumed,
                        resumed == 1 ? "" : "s");
        if (bad) std::printf("%d frame%s skipped (unreadable data)\n", bad, bad == 1 ? "" : "s");
        if (limited)
            std::printf("stopped after %d frames (--stop-after); --resume continues\n", written);
        if (gInterrupted)
            throw Error("interrupted after " + std::to_string(written) +
                        " frames; every written frame is whole: run again with --resume to "
                        "continue");
    });
}

}  // namespace fluoray::cli
