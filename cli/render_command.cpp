// fluoray render FILE -o OUT [options]: FILE is a data file, a scene file (.json) or a
// FluoRender project (.vrp). Under mpirun (a build with FLUORAY_MPI) the ranks split the
// volume into bricks and composite them with IceT (cluster/rank_marcher.h); rank 0 writes.
#include <cstdio>

#include "api/dataset_provider.h"
#include "cli/command.h"
#include "cli/read_flags.h"
#include "cli/render_flags.h"
#include "io/span_reader.h"
#ifdef FLUORAY_WITH_MPI
#include "cluster/brick_provider.h"
#include "cluster/mpi_job.h"
#include "cluster/rank_marcher.h"
#include "core/error.h"
#endif

namespace fluoray::cli {

void AddRenderCommand(CLI::App &app) {
    auto opt = std::make_shared<RenderFlags>();
    auto input = std::make_shared<std::string>();
    CLI::App *cmd = app.add_subcommand(
        "render",
        "Render a data file (all channels, FluoRender's defaults) or a scene file (.json)");
    cmd->add_option("FILE", *input, "Data file (TIFF, ImageJ hyperstack, ...) or scene .json")
        ->required();
    auto read = std::make_shared<ReadFlags>();
    AddRenderFlags(cmd, *opt);
    cmd->add_option("--aov", opt->aov,
                    "Also write the frame's stage images (each channel's march, depth, overlays, "
                    "tone map input and output, equalization levels, final) as the parts of "
                    "this multi-part EXR (docs/conformance.md)");
    AddReadFlags(cmd, *read);
    cmd->callback([opt, input, cmd, read] {
#ifdef FLUORAY_WITH_MPI
        // Across the ranks of an MPI job: each reads its brick only (cluster/brick_provider.h).
        const cluster::MpiJob *job = cluster::CurrentJob();
        if (job && job->Size() > 1) {
            if (cmd->count("--auto-contrast"))
                throw Error(
                    "--auto-contrast: needs every voxel in one process; not across MPI "
                    "ranks (fit the thresholds once, then pass --low and --offset)");
            auto bricks =
                std::make_shared<cluster::RankBrickProvider>(*job, ReadOptionsFromFlags(*read));
            Scene scene = SceneFromInput(*input, *bricks, *opt, *cmd, nullptr);
            for (const std::string &m : opt->meshes) scene.meshes.push_back(ParseMeshOption(m));
            cluster::RankMarcher marcher(*job, bricks);
            RenderAndWrite(scene, *bricks, *opt, &marcher, job->Rank() == 0);
            return;
        }
#endif
        MapCachedFiles(true);  // a one-shot process (io/span_reader.h)
        DatasetProvider provider(ReadOptionsFromFlags(*read),
                                 RenderOptionsFromFlags(*opt).memoryBudgetBytes);
        Scene scene = SceneFromInput(*input, provider, *opt, *cmd, nullptr);
        for (const std::string &m : opt->meshes) scene.meshes.push_back(ParseMeshOption(m));
        RenderAndWrite(scene, provider, *opt);
    });
}

}  // namespace fluoray::cli
