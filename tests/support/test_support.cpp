#include "support/test_support.h"

#include "core/inspect.h"

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <thread>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

namespace peabody::test {

namespace fs = std::filesystem;

TempDir::TempDir() {
    std::random_device rd;
    for (int attempt = 0; attempt < 100; ++attempt) {
        fs::path p = fs::temp_directory_path() / ("peabody-test-" + std::to_string(rd()));
        if (fs::create_directory(p)) {
            path_ = p;
            return;
        }
    }
    throw std::runtime_error("cannot create a temporary folder");
}

TempDir::~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
}

std::string TempDir::write(const std::string& name, const std::string& text) const {
    fs::path p = path_ / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
}

std::string read_text(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

static double now_seconds() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

PeabodyProcess::PeabodyProcess(const std::vector<std::string>& args, const std::string& cwd,
                               const std::vector<std::string>& env, long file_size_limit) {
    const std::string out_path = (capture_.path() / "out").string(), err_path = (capture_.path() / "err").string();
    std::vector<std::string> argv_strings{PEABODY_EXE};
    argv_strings.insert(argv_strings.end(), args.begin(), args.end());
    start_ = now_seconds();
    pid_ = fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
        // The child: only async-signal-safe work and exec from here.
        int in = ::open("/dev/null", O_RDONLY);
        int out = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        int err = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (in < 0 || out < 0 || err < 0) _exit(126);
        ::dup2(in, 0), ::dup2(out, 1), ::dup2(err, 2);
        if (!cwd.empty() && ::chdir(cwd.c_str()) != 0) _exit(126);
        for (const std::string& e : env) ::putenv(const_cast<char*>(e.c_str()));
        if (file_size_limit >= 0) {
            ::signal(SIGXFSZ, SIG_IGN);  // kept across exec: writes fail with EFBIG instead
            struct rlimit limit {static_cast<rlim_t>(file_size_limit), static_cast<rlim_t>(file_size_limit)};
            if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) _exit(126);
        }
        std::vector<char*> argv;
        for (std::string& a : argv_strings) argv.push_back(a.data());
        argv.push_back(nullptr);
        ::execv(argv[0], argv.data());
        _exit(127);
    }
}

PeabodyProcess::~PeabodyProcess() {
    if (pid_ > 0 && !exited_) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, nullptr, 0);
    }
}

void PeabodyProcess::signal(int sig) const {
    if (pid_ > 0 && !exited_) ::kill(pid_, sig);
}

bool PeabodyProcess::wait_until_stopped(double timeout_seconds) {
    const double deadline = now_seconds() + timeout_seconds;
    for (;;) {
        int status = 0;
        struct rusage usage {};
        const pid_t done = ::wait4(pid_, &status, WNOHANG | WUNTRACED, &usage);
        if (done == pid_) {
            if (WIFSTOPPED(status)) return true;
            exited_ = true;
            status_ = status;
            usage_ = usage;
            return false;
        }
        if (done < 0 && errno != EINTR) throw std::runtime_error("wait4 failed");
        if (now_seconds() > deadline) return false;
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
}

RunResult PeabodyProcess::wait(double timeout_seconds) {
    RunResult r;
    int status = status_;
    struct rusage usage = usage_;
    const double deadline = start_ + timeout_seconds;
    while (!exited_) {
        pid_t done = ::wait4(pid_, &status, WNOHANG, &usage);
        if (done == pid_) break;
        if (done < 0 && errno != EINTR) throw std::runtime_error("wait4 failed");
        if (now_seconds() > deadline && !r.timed_out) {
            r.timed_out = true;
            ::kill(pid_, SIGKILL);
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    pid_ = -1;
    r.seconds = now_seconds() - start_;
    r.max_rss_kb = usage.ru_maxrss;
    if (WIFEXITED(status))
        r.exit_code = WEXITSTATUS(status);
    else if (WIFSIGNALED(status))
        r.exit_code = 128 + WTERMSIG(status);
    r.out = read_text((capture_.path() / "out").string());
    r.err = read_text((capture_.path() / "err").string());
    return r;
}

RunResult run_peabody(const std::vector<std::string>& args, const std::string& cwd, const std::vector<std::string>& env,
                      double timeout_seconds) {
    return PeabodyProcess(args, cwd, env).wait(timeout_seconds);
}

}  // namespace peabody::test

namespace peabody::test {

std::vector<std::string> Loaded::messages() const {
    std::vector<std::string> out;
    for (const Diagnostic& d : sink.diagnostics()) {
        std::string text = format_diagnostic(d, sources);
        // Skip "in file included from" lines: the diagnostic's own line is the
        // first that does not start with "in ".
        std::istringstream lines(text);
        std::string line;
        while (std::getline(lines, line))
            if (line.rfind("in ", 0) != 0) break;
        out.push_back(line);
    }
    return out;
}

const Figure& Loaded::figure(const std::string& name) const {
    const Figure* f = scene.find_figure(name);
    if (!f) throw std::runtime_error("no figure " + name);
    return *f;
}

std::unique_ptr<Loaded> load_text(const std::string& text, const std::map<std::string, std::string>& files) {
    auto loaded = std::make_unique<Loaded>();
    MemoryFiles memory;
    for (const auto& [path, body] : files) memory.add(path, body);
    LoadOptions options;
    options.files = &memory;
    options.load_psurfs = false;
    loaded->scene = load_scene_text("main.env", text, options, loaded->sources, loaded->sink);
    return loaded;
}

const PosedSegment& posed_segment(const PosedScene& p, const std::string& figure, const std::string& segment) {
    for (const PosedFigure& f : p.figures)
        if (f.name == figure)
            for (const PosedSegment& s : f.segments)
                if (s.name == segment) return s;
    throw std::runtime_error("no segment " + figure + "." + segment);
}

nlohmann::ordered_json inspect_json_of(const Scene& scene, const SceneState& state) {
    Pose pose(scene);
    pose_scene(scene, state, pose);
    return inspect_json(PoseView(scene, pose, state));
}
nlohmann::ordered_json inspect_json_of(const Scene& scene) { return inspect_json_of(scene, initial_state(scene)); }

std::string inspect_text_of(const Scene& scene, const SceneState& state) {
    Pose pose(scene);
    pose_scene(scene, state, pose);
    return inspect_text(PoseView(scene, pose, state));
}
std::string inspect_text_of(const Scene& scene) { return inspect_text_of(scene, initial_state(scene)); }

::testing::AssertionResult matrix_near(const Transform& m, const std::vector<double>& expected, double tol) {
    if (expected.size() != 16) return ::testing::AssertionFailure() << "expected 16 numbers";
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
            if (std::abs(m[r][c] - expected[static_cast<size_t>(r * 4 + c)]) > tol) {
                std::ostringstream os;
                os << "entry [" << r << "][" << c << "] is " << m[r][c] << ", expected "
                   << expected[static_cast<size_t>(r * 4 + c)] << "\nmatrix:\n";
                for (int rr = 0; rr < 4; ++rr)
                    os << "  " << m[rr][0] << " " << m[rr][1] << " " << m[rr][2] << " " << m[rr][3] << "\n";
                return ::testing::AssertionFailure() << os.str();
            }
    return ::testing::AssertionSuccess();
}

}  // namespace peabody::test
