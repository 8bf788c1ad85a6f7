// Helpers shared by the tests: temporary folders, files, and running the
// peabody executable as a user would.
#pragma once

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
};

// Runs the built peabody executable with `args` in folder `cwd` (empty: the
// current one), capturing both streams.
RunResult run_peabody(const std::vector<std::string>& args, const std::string& cwd = {});

std::string read_text(const std::string& path);

}  // namespace peabody::test
