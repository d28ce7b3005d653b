// fluoray movie INPUT -o OUT [options]: a rotation, a time-lapse, both at once, or key
// frames from the scene file, written as a numbered image sequence or an MP4 through
// ffmpeg. The plan and the loop are api/movie.h's; this file turns flags into them,
// shows progress, and makes Ctrl-C stop after the current frame (a second one kills).
// Under mpirun (a build with FLUORAY_MPI) the ranks share the frames (cluster/frame_counter.h)
// and rank 0 alone reports; with --bricks every rank draws every frame from its brick of
// the volume and rank 0 writes (cluster/brick_movie.h).
#include <signal.h>

#include <csignal>
#include <cstdio>
#include <memory>

#include "api/lazy_provider.h"
#include "api/movie.h"
#include "api/open_scene.h"
#include "cli/command.h"
#include "cli/progress.h"
#include "cli/read_flags.h"
#include "cli/render_flags.h"
#include "core/error.h"
#include "core/parallel.h"
#include "io/span_reader.h"
#ifdef FLUORAY_WITH_MPI
#include "cluster/brick_movie.h"
#include "cluster/frame_counter.h"
#include "cluster/mpi_job.h"
#endif

namespace fluoray::cli {

namespace {

volatile std::sig_atomic_t gInterrupted = 0;

void OnInterrupt(int) {
    gInterrupted = 1;
}  // SA_RESETHAND: a second Ctrl-C kills

struct MovieFlags {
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
    bool bricks = false;
};

// SIGINT sets gInterrupted while alive; the previous handler comes back after.
class InterruptScope {
  public:
    InterruptScope() {
        struct sigaction action {};
        action.sa_handler = OnInterrupt;
        action.sa_flags = SA_RESETHAND;
        sigemptyset(&action.sa_mask);
        gInterrupted = 0;
        sigaction(SIGINT, &action, &previous_);
    }
    ~InterruptScope() { sigaction(SIGINT, &previous_, nullptr); }

  private:
    struct sigaction previous_ {};
};

void PrintSummary(const MovieStats &st, const std::string &output) {
    auto share = [&](double s) { return st.seconds > 0 ? 100.0 * s / st.seconds : 0.0; };
    std::printf(
        "wrote %d frame%s to %s in %s (%.2f frames/s); waiting for data %.0f%%, rendering "
        "%.0f%%, writing %.0f%% beside the rendering (waiting for it %.0f%%); cache: %llu hits, "
        "%llu misses, %llu read ahead (%llu used), peak %.1f of %.1f MiB\n",
        st.written, st.written == 1 ? "" : "s", output.c_str(),
        Progress::Duration(st.seconds).c_str(), st.seconds > 0 ? st.written / st.seconds : 0.0,
        share(st.readSeconds), share(st.renderSeconds), share(st.writeSeconds),
        share(st.writeWaitSeconds), (unsigned long long)st.cache.hits,
        (unsigned long long)st.cache.misses, (unsigned long long)st.cache.readAheadLoads,
        (unsigned long long)st.cache.readAheadUsed, st.cache.peakBytes / 1048576.0,
        st.cache.budgetBytes / 1048576.0);
    if (st.resumed)
        std::printf("%d frame%s already on disk (--resume)\n", st.resumed,
                    st.resumed == 1 ? "" : "s");
    if (st.skipped)
        std::printf("%d frame%s skipped (unreadable data)\n", st.skipped,
                    st.skipped == 1 ? "" : "s");
}

}  // namespace

void AddMovieCommand(CLI::App &app) {
    auto opt = std::make_shared<RenderFlags>();
    auto mo = std::make_shared<MovieFlags>();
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
    cmd->add_flag("--bricks", mo->bricks,
                  "Across MPI ranks: split each frame's volume into one brick per rank (every "
                  "rank draws every frame from its brick, rank 0 writes) instead of handing "
                  "whole frames to the ranks; for a volume too large for one node");
    AddRenderFlags(cmd, *opt, /*withOutput=*/false);
    auto read = std::make_shared<ReadFlags>();
    AddReadFlags(cmd, *read);

    cmd->callback([opt, mo, input, cmd, read] {
        SetThreadCount(opt->threads);
        MapCachedFiles(true);  // a one-shot process (io/span_reader.h)
        MovieOutput output;
        output.path = opt->output;
        output.write.bits = opt->bits;
        output.fps = mo->fps;
        output.resume = mo->resume;
        output.skipBadFrames = mo->skipBadFrames;
        output.perFrameRange = mo->perFrameRange;
        output.brightnessCsv = mo->brightnessCsv;
        output.stopAfter = mo->stopAfter;
        CheckMovieOutput(output);
        const RenderOptions options = RenderOptionsFromFlags(*opt);
#ifdef FLUORAY_WITH_MPI
        // One volume split into bricks across the ranks: every rank draws every frame.
        const cluster::MpiJob *bricksJob = cluster::CurrentJob();
        if (mo->bricks && bricksJob && bricksJob->Size() > 1) {
            if (cmd->count("--auto-contrast"))
                throw Error(
                    "--auto-contrast: needs every voxel in one process; not with --bricks "
                    "(fit the thresholds once, then pass --low and --offset)");
            auto bricks = std::make_shared<cluster::RankBrickProvider>(*bricksJob,
                                                                       ReadOptionsFromFlags(*read));
            std::vector<Keyframe> keys;
            Scene base = SceneFromInput(*input, *bricks, *opt, *cmd, &keys);
            const int timePoints = MovieTimePoints(base, *bricks);
            MovieSpec spec;
            spec.frames = mo->frames;
            ParseEasing(mo->easing, &spec.easing);
            if (cmd->count("--rotate"))
                spec.rotation = ParseRotation(mo->rotate.empty() ? "y:360" : mo->rotate);
            if (!mo->time.empty()) spec.timePoints = ParseTimePoints(mo->time, timePoints);
            const std::vector<Scene> plan = PlanMovie(base, keys, spec, timePoints);
            cluster::RankMarcher marcher(*bricksJob, bricks);
            const bool root = bricksJob->Rank() == 0;
            InterruptScope interrupts;
            Progress progress(int(plan.size()));
            MovieStats st;
            try {
                st = cluster::WriteBrickMovie(*bricksJob, plan, *bricks, marcher, output, options,
                                              [&](const MovieProgress &p) {
                                                  if (!p.warning.empty()) {
                                                      progress.Finish();
                                                      std::fprintf(stderr, "fluoray: %s\n",
                                                                   p.warning.c_str());
                                                  }
                                                  progress.Update(p.done, p.resumed, p.what);
                                                  return !gInterrupted;
                                              });
            } catch (...) {
                if (root) progress.Finish();
                throw;
            }
            if (!root) return;
            progress.Finish();
            PrintSummary(st, output.path);
            if (st.stopped && !gInterrupted)
                std::printf("stopped after %d frames (--stop-after); --resume continues\n",
                            st.written);
            if (gInterrupted)
                throw Error("interrupted after " + std::to_string(st.written) +
                            " frames; every written frame is whole: run again with --resume to "
                            "continue");
            return;
        }
#endif
        const uint64_t budget =
            mo->cacheMb >= 0.0 ? uint64_t(mo->cacheMb * 1048576.0) : DefaultCacheBytes();
        LazyProvider provider(budget, !mo->noReadAhead, ReadOptionsFromFlags(*read),
                              options.memoryBudgetBytes);

        // The base scene, its key frames, and the plan (api/movie.h states it).
        std::vector<Keyframe> keys;
        Scene base = SceneFromInput(*input, provider, *opt, *cmd, &keys);
        provider.Open(SceneFiles(base));
        const int timePoints = MovieTimePoints(base, provider);
        MovieSpec spec;
        spec.frames = mo->frames;
        ParseEasing(mo->easing, &spec.easing);
        if (cmd->count("--rotate"))
            spec.rotation = ParseRotation(mo->rotate.empty() ? "y:360" : mo->rotate);
        if (!mo->time.empty()) spec.timePoints = ParseTimePoints(mo->time, timePoints);
        const std::vector<Scene> plan = PlanMovie(base, keys, spec, timePoints);

        // Across the ranks of an MPI job: frames handed out as they finish; rank 0 reports.
        std::unique_ptr<FrameQueue> queue;
        bool reporter = true;
#ifdef FLUORAY_WITH_MPI
        const cluster::MpiJob *job = cluster::CurrentJob();
        if (job && job->Size() > 1) {
            queue = std::make_unique<cluster::FrameCounter>(*job);
            reporter = job->Rank() == 0;
        }
#endif

        InterruptScope interrupts;
        Progress progress(int(plan.size()));
        MovieStats st;
        try {
            st = WriteMovie(
                plan, provider, output, options,
                [&](const MovieProgress &p) {
                    if (!p.warning.empty()) {
                        if (reporter) progress.Finish();
                        std::fprintf(stderr, "fluoray: %s\n", p.warning.c_str());
                    }
                    if (reporter) progress.Update(p.done, p.resumed, p.what);
                    return !gInterrupted;
                },
                queue.get());
        } catch (...) {
            if (reporter) progress.Finish();
            throw;
        }
        if (reporter) progress.Finish();
#ifdef FLUORAY_WITH_MPI
        if (queue) {
            queue.reset();  // collective: every rank has drawn its last frame
            st = cluster::SumMovieStats(*job, st);
        }
#endif
        if (!reporter) return;
        PrintSummary(st, output.path);
        if (st.stopped && !gInterrupted)
            std::printf("stopped after %d frames (--stop-after); --resume continues\n", st.written);
        if (gInterrupted)
            throw Error("interrupted after " + std::to_string(st.written) +
                        " frames; every written frame is whole: run again with --resume to "
                        "continue");
    });
}

}  // namespace fluoray::cli
