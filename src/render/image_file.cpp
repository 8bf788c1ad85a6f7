#include "render/image_file.h"

#include <OpenImageIO/filesystem.h>
#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "core/error.h"
#include "render/atomic_file.h"

namespace fs = std::filesystem;

namespace peabody {

void write_image_file(std::unique_ptr<OIIO::ImageOutput> out, const fs::path& target, const OIIO::ImageSpec& spec,
                      const std::function<bool(OIIO::ImageOutput&)>& write_pixels, std::vector<unsigned char>& encoded,
                      const ImageFileHooks& hooks) {
    const fs::path temp = temporary_path(target);
    encoded.clear();
    OIIO::Filesystem::IOVecOutput memory(encoded);
    const bool in_memory = out->supports("ioproxy") != 0;
    if (in_memory) out->set_ioproxy(&memory);
    errno = 0;
    bool ok = out->open(temp.string(), spec);
    if (ok && !in_memory && hooks.mid_write) hooks.mid_write();
    ok = ok && write_pixels(*out) && out->close();
    if (!ok) {
        // OIIO's message for a failed write may not say why ("Failed to write
        // pixel data"); the system's reason, when it is one a user can act on,
        // is added.
        const int why = errno;
        std::string error = out->geterror();
        // OIIO names the hidden temporary; the user knows the target.
        for (size_t at = error.find(temp.string()); at != std::string::npos; at = error.find(temp.string(), at))
            error.replace(at, temp.string().size(), target.string());
        if (!in_memory &&
            (why == ENOSPC || why == EFBIG || why == EDQUOT || why == EIO || why == EROFS || why == EACCES ||
             why == EPERM) &&
            error.find(std::strerror(why)) == std::string::npos)
            error += fmt::format("{}{}", error.empty() ? "" : ": ", std::strerror(why));
        out.reset();
        std::error_code ignored;
        if (!in_memory) fs::remove(temp, ignored);
        throw Error(fmt::format("cannot write '{}': {}", target.string(), error.empty() ? "unknown error" : error));
    }
    out.reset();
    if (in_memory) write_temporary(temp, target, encoded, hooks.mid_write);
    commit_temporary(temp, target, hooks.before_rename);
}

}  // namespace peabody
