// How fast peabody answers when it writes no image: `peabody check` of the
// default scene and `peabody --version`, each a whole process (spawn, load,
// run, exit), against `/bin/true` spawned the same way in the same run, the
// floor any command pays. The summary line gives the medians in
// milliseconds and each over true's:
//   startup: check_ms=M version_ms=V true_ms=T check_over_true=A version_over_true=B
// The target is M and V under 30 ms on a 2-core machine: the commands that
// write no image never load the image and colour libraries
// (apps/peabody/imaging_module.h).
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "summary_reporter.h"

extern char** environ;

namespace {

// Runs argv to completion with its output thrown away; throws if it cannot
// start or does not exit 0, so a failing command never passes as a fast one.
void run(const std::vector<std::string>& args) {
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
    pid_t pid = 0;
    int err = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (err != 0) throw std::runtime_error("cannot start " + args[0]);
    int status = 0;
    if (waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
        throw std::runtime_error(args[0] + " failed");
}

void bench_command(benchmark::State& state, std::vector<std::string> args) {
    try {
        run(args);  // once untimed: the page cache, as on every run after the first
        for (auto _ : state) run(args);
    } catch (const std::exception& e) {
        state.SkipWithError(e.what());
    }
}

}  // namespace

BENCHMARK_CAPTURE(bench_command, true, std::vector<std::string>{"/bin/true"})
    ->UseRealTime()->Unit(benchmark::kMillisecond)->Repetitions(9)->ReportAggregatesOnly(true);
BENCHMARK_CAPTURE(bench_command, version, std::vector<std::string>{PEABODY_EXE, "--version"})
    ->UseRealTime()->Unit(benchmark::kMillisecond)->Repetitions(9)->ReportAggregatesOnly(true);
BENCHMARK_CAPTURE(bench_command, check, std::vector<std::string>{PEABODY_EXE, "check", PEABODY_SCENES "/default.env"})
    ->UseRealTime()->Unit(benchmark::kMillisecond)->Repetitions(9)->ReportAggregatesOnly(true);

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    peabody::bench::SummaryReporter reporter;
    benchmark::RunSpecifiedBenchmarks(&reporter);
    benchmark::Shutdown();
    const double t = reporter.median_s["bench_command/true"], v = reporter.median_s["bench_command/version"],
                 c = reporter.median_s["bench_command/check"];
    if (t <= 0 || v <= 0 || c <= 0) {
        std::printf("startup: failed (a command did not run; see above)\n");
        return 1;
    }
    std::printf("startup: check_ms=%.1f version_ms=%.1f true_ms=%.1f check_over_true=%.1f version_over_true=%.1f\n",
                c * 1e3, v * 1e3, t * 1e3, c / t, v / t);
    return 0;
}
