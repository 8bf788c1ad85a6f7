// Helpers shared by the tests: temporary folders, files, and running the
// peabody executable as a user would.
#pragma once

#include <sys/resource.h>

#include <filesystem>
#include <string>
#include <vector>

namespace peabody::test {

// A fresh folder under the system temp dir, removed when the object dies.
class TempDir {
public:
    TempDir();
    ~TempDir();
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::filesystem::path& path() const { return path_; }
    // Writes `text` to path()/name (creating folders) and returns the full path.
    std::string write(const std::string& name, const std::string& text) const;

private:
    std::filesystem::path path_;
};

struct RunResult {
    int exit_code = -1;  // exit status, or 128 + signal when killed
    std::string out;
    std::string err;
    double seconds = 0;      // wall time
    long max_rss_kb = 0;     // the process's peak resident memory (getrusage)
    bool timed_out = false;  // killed by the harness's deadline
};

// The built peabody executable running in the background, its streams going
// to files; for tests that signal it mid-run. Killed if still running when
// destroyed.
class PeabodyProcess {
public:
    // `file_size_limit` (bytes, when >= 0) is set as the child's RLIMIT_FSIZE,
    // with SIGXFSZ ignored, so that its writes fail like on a full disk.
    PeabodyProcess(const std::vector<std::string>& args, const std::string& cwd = {},
                   const std::vector<std::string>& env = {}, long file_size_limit = -1);
    ~PeabodyProcess();
    PeabodyProcess(const PeabodyProcess&) = delete;
    PeabodyProcess& operator=(const PeabodyProcess&) = delete;
    void signal(int sig) const;
    // Waits until the process stops (SIGSTOP: a PEABODY_TEST_STOP_AT hook,
    // src/render/fault_point.h); false when it exits first or past
    // `timeout_seconds`, and wait() then reports how it ended.
    bool wait_until_stopped(double timeout_seconds = 300);
    // Waits for the exit; past `timeout_seconds` kills it (SIGKILL) and
    // reports timed_out.
    RunResult wait(double timeout_seconds = 300);

private:
    TempDir capture_;
    int pid_ = -1;
    double start_ = 0;
    bool exited_ = false;  // reaped by wait_until_stopped: status_ and usage_ hold how
    int status_ = 0;
    struct rusage usage_ {};
};

// Runs the built peabody executable with `args` in folder `cwd` (empty: the
// current one), capturing both streams; `env` holds extra "NAME=value"s.
RunResult run_peabody(const std::vector<std::string>& args, const std::string& cwd = {},
                      const std::vector<std::string>& env = {}, double timeout_seconds = 300);

std::string read_text(const std::string& path);

}  // namespace peabody::test

#include "core/error.h"

namespace peabody::test {

// The message of the Error `body` throws, or "" when it throws none: for
// the functions that report errors by throwing one (core/error.h).
template <class Body>
std::string error_of(Body&& body) {
    try {
        body();
    } catch (const Error& e) {
        return e.what();
    }
    return {};
}

}  // namespace peabody::test

#include <map>
#include <memory>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/diagnostics.h"
#include "core/file_search.h"
#include "core/loader.h"
#include "core/posed_scene.h"
#include "core/posing.h"
#include "core/transform.h"

namespace peabody::test {

// An environment loaded from memory: "main.env" holds `text`, `files` any
// other file it names (paths relative to the same folder).
struct Loaded {
    SourceManager sources;
    DiagnosticSink sink;
    Scene scene;
    // Every diagnostic, formatted as the command line prints it.
    std::string diagnostics() const { return format_diagnostics(sink, sources); }
    // First line of each diagnostic: "main.env:3:5: error: message".
    std::vector<std::string> messages() const;
    const Figure& figure(const std::string& name) const;
};

std::unique_ptr<Loaded> load_text(const std::string& text, const std::map<std::string, std::string>& files = {});

// Compares a transform with 16 numbers given row by row.
::testing::AssertionResult matrix_near(const Transform& m, const std::vector<double>& expected, double tol = 1e-6);

// The posed segment FIGURE.SEGMENT; throws if there is none.
const PosedSegment& posed_segment(const PosedScene& p, const std::string& figure, const std::string& segment);

// What `peabody inspect` prints (inspect.h) for `scene` posed in `state`.
nlohmann::ordered_json inspect_json_of(const Scene& scene, const SceneState& state);
nlohmann::ordered_json inspect_json_of(const Scene& scene);  // the initial state
std::string inspect_text_of(const Scene& scene, const SceneState& state);
std::string inspect_text_of(const Scene& scene);

}  // namespace peabody::test
