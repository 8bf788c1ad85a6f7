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

void write_temporary(const fs::path& temp, const fs::path& target, std::span<const unsigned char> bytes,
                     const std::function<void()>& after_create) {
    auto fail = [&](int why, int fd) {
        if (fd >= 0) ::close(fd);
        std::error_code ignored;
        fs::remove(temp, ignored);
        throw Error(fmt::format("cannot write '{}': {}", target.string(), std::strerror(why)));
    };
    const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0) fail(errno, -1);
    if (after_create) after_create();
    size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0 && errno == EINTR) continue;
        // write() returning 0 for a non-empty request has no errno to give;
        // it means the device took nothing, as when it is full.
        if (n <= 0) fail(n < 0 ? errno : ENOSPC, fd);
        done += static_cast<size_t>(n);
    }
    if (::close(fd) != 0) fail(errno, -1);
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
