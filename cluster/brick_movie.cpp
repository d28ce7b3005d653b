#include "cluster/brick_movie.h"

#include <chrono>
#include <filesystem>
#include <memory>

#include "cluster/mpi_comm.h"
#include "core/error.h"
#include "io/frame_pattern.h"
#include "io/image_io.h"
#include "io/video_writer.h"
#include "render/scene_renderer.h"

namespace fluoray::cluster {

namespace {

double Seconds(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

MovieStats WriteBrickMovie(const MpiJob &job, const std::vector<Scene> &plan,
                           RankBrickProvider &bricks, RankMarcher &marcher,
                           const MovieOutput &output, const RenderOptions &optionsIn,
                           const MovieProgressFn &progress) {
    const auto start = std::chrono::steady_clock::now();
    CheckMovieOutput(output);
    if (plan.empty()) throw Error("movie: no frames to make");
    if (!output.brightnessCsv.empty())
        throw Error("--brightness-csv: not with --bricks across MPI ranks");
    const bool root = job.Rank() == 0;
    const int n = int(plan.size());
    const bool video = IsVideoFile(output.path);
    std::unique_ptr<FramePattern> pattern;
    if (!video) pattern = std::make_unique<FramePattern>(output.path);
    MovieStats stats;
    stats.frames = n;

    // 1. Which frames to write: rank 0 looks, every rank learns.
    std::vector<char> todo(size_t(n), 1);
    if (root && output.resume && pattern)
        for (int i = 0; i < n; ++i) todo[size_t(i)] = !std::filesystem::exists(pattern->Name(i));
    if (job.Active()) MPI_Bcast(todo.data(), n, MPI_CHAR, 0, CommOf(job));
    for (char t : todo) stats.resumed += !t;
    if (!output.perFrameRange) bricks.FixRanges(plan[0].frame);

    // 2. Rank 0's writer (its failure stops every rank).
    std::unique_ptr<VideoWriter> writer;
    std::string error;
    if (root) {
        try {
            const std::filesystem::path dir =
                std::filesystem::path(video ? output.path : pattern->Name(0)).parent_path();
            std::error_code ec;
            if (!dir.empty()) std::filesystem::create_directories(dir, ec);
            if (video)
                writer = std::make_unique<VideoWriter>(output.path, plan[0].width, plan[0].height,
                                                       output.fps);
        } catch (const Error &e) {
            error = e.what();
        }
    }
    job.CheckAll(error);

    // 3. Every frame in order, drawn by every rank, written by rank 0.
    RenderOptions options = optionsIn;
    options.marcher = &marcher;
    WriteOptions writeOptions = output.write;
    writeOptions.fastPng = true;  // as WriteMovie writes them
    MovieProgress report;
    report.frames = n;
    report.resumed = stats.resumed;
    Image previous;  // a video's stand-in for a frame that cannot be read
    for (int i = 0; i < n; ++i) {
        report.warning.clear();
        report.done = i + 1;
        const Scene &scene = plan[size_t(i)];
        if (!todo[size_t(i)]) {
            report.what = "(exists)";
        } else {
            Image img;
            bool bad = false;
            const auto t0 = std::chrono::steady_clock::now();
            try {
                img = RenderScene(scene, bricks, options);
                stats.renderSeconds += Seconds(t0);
            } catch (const Error &e) {
                // Reads and marches fail on every rank at once (MpiJob::CheckAll).
                const std::string what =
                    std::string(e.what()) + " (movie frame " + std::to_string(i) + ")";
                if (!output.skipBadFrames) throw Error(what);
                report.warning = "skipping frame " + std::to_string(i) + ": " + what;
                ++stats.skipped;
                bad = true;
            }
            bricks.EndFrame();
            if (root && (!bad || writer)) {
                const auto t1 = std::chrono::steady_clock::now();
                try {
                    if (writer)
                        writer->Write(!bad                 ? img
                                      : previous.width > 0 ? previous
                                                           : Image(scene.width, scene.height));
                    else
                        WriteImage(pattern->Name(i), img, writeOptions);
                } catch (const Error &e) {
                    error = e.what();
                }
                stats.writeSeconds += Seconds(t1);
            }
            job.CheckAll(error);
            if (!bad) {
                ++stats.written;
                if (writer) previous = std::move(img);
            }
            report.what = writer    ? "time point " + std::to_string(scene.frame)
                          : pattern ? pattern->Name(i)
                                    : std::string();
        }
        int stop = root && progress && !progress(report) ? 1 : 0;
        if (todo[size_t(i)] && output.stopAfter > 0 && stats.written >= output.stopAfter) stop = 1;
        if (job.MaxOverRanks(stop)) {
            stats.stopped = true;
            break;
        }
    }
    if (writer) writer->Finish();
    stats.seconds = Seconds(start);
    return stats;
}

}  // namespace fluoray::cluster
