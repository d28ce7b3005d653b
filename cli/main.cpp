// fluoray: a CPU volume renderer for confocal and fluorescence microscopy.
#include <cstdio>
#include <exception>

#include "cli/command.h"
#include "core/allocation.h"
#include "core/error.h"

int main(int argc, char **argv) {
    fluoray::KeepLargeAllocations();  // frames reuse their buffers (core/allocation.h)
    CLI::App app{"fluoray: CPU volume rendering of confocal and fluorescence microscopy data",
                 "fluoray"};
    app.require_subcommand(1);
    app.set_version_flag("--version", "fluoray 0.1.0");
    fluoray::cli::AddInfoCommand(app);
    fluoray::cli::AddRenderCommand(app);
    fluoray::cli::AddDemoCommand(app);
    fluoray::cli::AddSceneCommand(app);
    fluoray::cli::AddTonemapCommand(app);
    fluoray::cli::AddCompareCommand(app);
    fluoray::cli::AddMovieCommand(app);
    fluoray::cli::AddServeCommand(app);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError &e) {
        return app.exit(e);
    } catch (const fluoray::Error &e) {
        std::fprintf(stderr, "fluoray: %s\n", e.what());
        return 1;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "fluoray: unexpected error: %s\n", e.what());
        return 1;
    }
    return 0;
}
