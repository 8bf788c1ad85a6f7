#include "render/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <fmt/format.h>

#include "core/error.h"

namespace fs = std::filesystem;

namespace peabody {

namespace {

// The file's bytes on disk before it is renamed into place, so that a crash
// of the machine (not only of peabody) never leaves an empty file under the
// final name.
bool sync_file(const fs::path& path) {
    int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return false;
    bool ok = ::fsync(fd) == 0;
    return ::close(fd) == 0 && ok;
}

}  // namespace

std::string host_name() {
    char name[256] = {};
    if (::gethostname(name, sizeof name - 1) != 0 || name[0] == '\0') return "localhost";
    for (char* c = name; *c; ++c)
        if (*c == '/' || *c == '.') *c = '_';  // one path component, no dots to split on
    return name;
}

fs::path temporary_path(const fs::path& target) {
    return target.parent_path() /
           fmt::format(".{}.{}.{}.tmp", target.filename().string(), host_name(), static_cast<long>(getpid()));
}

void create_parent_folder(const fs::path& target) {
    if (!target.has_parent_path()) return;
    std::error_code ec;
    fs::create_directories(target.parent_path(), ec);
    if (ec)
        throw Error(fmt::format("cannot write '{}': cannot create the folder '{}': {}", target.string(),
                                target.parent_path().string(), ec.message()));
}

void commit_temporary(const fs::path& temp, const fs::path& target, const std::function<void()>& before_rename) {
    std::error_code ec;
    if (!sync_file(temp)) {
        const std::string error = std::strerror(errno);
        fs::remove(temp, ec);
        throw Error(fmt::format("cannot write '{}': {}", target.string(), error));
    }
    if (before_rename) before_rename();
    fs::rename(temp, target, ec);
    if (ec) {
        std::error_code ignored;
        fs::remove(temp, ignored);
        throw Error(fmt::format("cannot write '{}': {}", target.string(), ec.message()));
    }
}

}  // namespace peabody
