// fluoray serve ROOT... : the data under the roots explored in a browser, rendered on
// this machine's CPUs (serve/, docs/serve.md).
#include <pthread.h>
#include <csignal>
#include <cstdio>
#include <thread>

#include "api/lazy_provider.h"
#include "cli/command.h"
#include "core/error.h"
#include "core/parallel.h"
#include "serve/http_server.h"
#include "serve/service.h"
#include "serve/token.h"

namespace fluoray::cli {

namespace {

bool IsLoopback(const std::string &host) {
    return host == "127.0.0.1" || host == "localhost" || host == "::1" ||
           host.rfind("127.", 0) == 0;
}

}  // namespace

void AddServeCommand(CLI::App &app) {
    struct Options {
        std::vector<std::string> roots;
        int port = 8080;
        std::string bind = "127.0.0.1";
        std::string tokenFile;
        int threads = 0;
        double cacheMb = -1.0;
        int maxSessions = 16;
        double previewMs = 45.0;
    };
    auto o = std::make_shared<Options>();
    CLI::App *cmd =
        app.add_subcommand("serve",
                           "Serve the data files under ROOT... to a browser viewer and a REST API "
                           "(docs/serve.md), rendering on this machine");
    cmd->add_option("ROOT", o->roots, "Data folders or files to serve")->required();
    cmd->add_option("--port", o->port, "TCP port (0: any free port, printed)")
        ->check(CLI::Range(0, 65535));
    cmd->add_option("--bind", o->bind,
                    "Address to listen on; anything but loopback requires the token");
    cmd->add_option("--token-file", o->tokenFile,
                    "File whose first line is the access token (else one is generated "
                    "when a token is needed)");
    cmd->add_option("--threads", o->threads, "Render threads (0: all cores)")
        ->check(CLI::Range(0, 4096));
    cmd->add_option("--cache-mb", o->cacheMb,
                    "Memory for opened volumes, MiB (default: a quarter of the available)");
    cmd->add_option("--max-sessions", o->maxSessions, "Open views at most")
        ->check(CLI::Range(1, 1024));
    cmd->add_option("--preview-ms", o->previewMs,
                    "Render time a preview frame aims at while the view moves")
        ->check(CLI::Range(5.0, 2000.0));
    cmd->callback([o] {
        serve::ServiceOptions so;
        so.roots = o->roots;
        so.maxSessions = o->maxSessions;
        so.previewBudgetMs = o->previewMs;
        so.cacheBytes = o->cacheMb >= 0.0 ? uint64_t(o->cacheMb * 1048576.0) : DefaultCacheBytes();
        const bool loopback = IsLoopback(o->bind);
        if (!o->tokenFile.empty())
            so.token = serve::ReadTokenFile(o->tokenFile);
        else if (!loopback)
            so.token = serve::GenerateToken();
        SetThreadCount(o->threads);

        // SIGINT and SIGTERM stop the server cleanly (its temporary files removed): they
        // are blocked here, before any thread starts, and waited for by one thread.
        sigset_t stopSignals;
        sigemptyset(&stopSignals);
        sigaddset(&stopSignals, SIGINT);
        sigaddset(&stopSignals, SIGTERM);
        pthread_sigmask(SIG_BLOCK, &stopSignals, nullptr);
        std::signal(SIGPIPE, SIG_IGN);

        serve::Service service(so);
        serve::HttpOptions ho;
        ho.bind = o->bind;
        ho.port = o->port;
        serve::HttpServer server(service, ho);
        std::thread waiter([&server, stopSignals] {
            int sig = 0;
            sigwait(&stopSignals, &sig);
            server.Stop();
        });
        try {
            server.Run([&](int port) {
                std::string host =
                    o->bind.find(':') != std::string::npos ? "[" + o->bind + "]" : o->bind;
                std::string url = "http://" + host + ":" + std::to_string(port) + "/";
                if (!so.token.empty()) url += "?token=" + so.token;
                std::printf("fluoray serve: %s\n", url.c_str());
                if (!so.token.empty() && o->tokenFile.empty())
                    std::printf(
                        "fluoray serve: token %s (give it as ?token=, a Bearer header "
                        "or --token-file next time)\n",
                        so.token.c_str());
                std::printf(
                    "fluoray serve: port %d, %d render threads, cache %.0f MiB, at most "
                    "%d sessions; Ctrl-C stops\n",
                    port, ThreadCount(), double(so.cacheBytes) / 1048576.0, so.maxSessions);
                std::fflush(stdout);
            });
        } catch (...) {
            pthread_kill(waiter.native_handle(), SIGTERM);
            waiter.join();
            throw;
        }
        pthread_kill(waiter.native_handle(), SIGTERM);  // wakes the waiter if Run ended alone
        waiter.join();
    });
}

}  // namespace fluoray::cli
