#include "core/file_io.h"

#include <fmt/format.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string_view>

namespace peabody {

std::string too_large_message(uint64_t max_bytes) {
    return fmt::format("it is larger than the limit file-bytes ({} bytes)", max_bytes);
}

std::variant<std::string, FileReadError> read_file(const std::string& path, uint64_t max_bytes) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) return FileReadError{std::strerror(errno)};
    if (S_ISDIR(st.st_mode)) return FileReadError{"is a directory"};
    // A device (/dev/zero, a disk) is never a peabody file; a pipe is, so
    // that `peabody check <(generate)` works.
    if (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode)) return FileReadError{"is a device, not a file"};
    if (S_ISSOCK(st.st_mode)) return FileReadError{"is a socket, not a file"};
    if (S_ISREG(st.st_mode) && static_cast<uint64_t>(st.st_size) > max_bytes)
        return FileReadError{too_large_message(max_bytes)};
    // O_NONBLOCK so that opening a named pipe nobody writes to does not hang;
    // reads then block as usual (and a pipe without a writer reads as empty).
    int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
    if (fd < 0) return FileReadError{std::strerror(errno)};
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
    std::string text;
    if (S_ISREG(st.st_mode)) text.reserve(static_cast<size_t>(st.st_size));
    char buffer[1 << 16];
    for (;;) {
        if (text.size() > max_bytes) {  // grew while read, or not a regular file
            ::close(fd);
            return FileReadError{too_large_message(max_bytes)};
        }
        ssize_t n = ::read(fd, buffer, sizeof buffer);
        if (n < 0) {
            if (errno == EINTR) continue;
            std::string message = std::strerror(errno);
            ::close(fd);
            return FileReadError{message};
        }
        if (n == 0) break;
        text.append(buffer, static_cast<size_t>(n));
    }
    ::close(fd);
    return text;
}

std::string write_file_atomic(const std::string& path, std::string_view bytes) {
    namespace fs = std::filesystem;
    fs::path target(path);
    fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
    // Missing folders are created, as for every file peabody writes.
    if (target.has_parent_path()) {
        std::error_code ec;
        fs::create_directories(dir, ec);
        if (ec) return fmt::format("cannot create the folder '{}': {}", dir.string(), ec.message());
    }
    std::string tmpl = (dir / ("." + target.filename().string() + ".tmpXXXXXX")).string();
    int fd = ::mkstemp(tmpl.data());
    if (fd < 0) return std::strerror(errno);
    size_t done = 0;
    while (done < bytes.size()) {
        ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0) {
            if (errno == EINTR) continue;
            std::string message = std::strerror(errno);
            ::close(fd);
            ::unlink(tmpl.c_str());
            return message;
        }
        done += static_cast<size_t>(n);
    }
    bool synced = ::fsync(fd) == 0;
    std::string sync_message = synced ? "" : std::strerror(errno);
    if (::close(fd) != 0 && synced) {
        synced = false;
        sync_message = std::strerror(errno);
    }
    if (!synced) {
        ::unlink(tmpl.c_str());
        return sync_message;
    }
    // mkstemp creates 0600; give the file the usual permissions.
    ::chmod(tmpl.c_str(), 0644);
    if (::rename(tmpl.c_str(), path.c_str()) != 0) {
        std::string message = std::strerror(errno);
        ::unlink(tmpl.c_str());
        return message;
    }
    return {};
}

}  // namespace peabody
