#include "support/test_support.h"

#include <sys/wait.h>
#include <unistd.h>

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

static std::string shell_quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

RunResult run_peabody(const std::vector<std::string>& args, const std::string& cwd, const std::vector<std::string>& env) {
    TempDir capture;
    std::string out_path = (capture.path() / "out").string();
    std::string err_path = (capture.path() / "err").string();
    std::string command;
    if (!cwd.empty()) command += "cd " + shell_quote(cwd) + " && ";
    if (!env.empty()) {
        command += "env";
        for (const std::string& e : env) command += " " + shell_quote(e);
        command += " ";
    }
    command += shell_quote(PEABODY_EXE);
    for (const std::string& a : args) command += " " + shell_quote(a);
    command += " </dev/null >" + shell_quote(out_path) + " 2>" + shell_quote(err_path);
    int status = std::system(command.c_str());
    RunResult r;
    if (WIFEXITED(status))
        r.exit_code = WEXITSTATUS(status);
    else if (WIFSIGNALED(status))
        r.exit_code = 128 + WTERMSIG(status);
    r.out = read_text(out_path);
    r.err = read_text(err_path);
    return r;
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
