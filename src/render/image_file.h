// One image file written through OpenImageIO, whole or not at all: the one
// way peabody's frames, contact sheets and difference pictures reach disk.
//
// The image is encoded in memory (OIIO's IOProxy), then written to a hidden
// temporary beside the target with every write() checked, flushed and
// renamed into place (atomic_file.h). Encoding in memory matters because the
// image libraries do not all report a failed write: libpng's writer can
// leave a short file and report success, libjpeg's ends the process. A
// format OIIO cannot encode into memory (HEIF) is written to the temporary
// by OIIO itself.
#pragma once

#include <OpenImageIO/imageio.h>

#include <filesystem>
#include <functional>
#include <memory>
#include <vector>

namespace peabody {

struct ImageFileHooks {
    std::function<void()> mid_write;      // the temporary exists, no pixel written yet
    std::function<void()> before_rename;  // the temporary is whole and flushed
};

// Opens `out` with `spec`, calls `write_pixels(out)` (false: OIIO's error),
// closes it and puts the file at `target`. `encoded` is the caller's buffer
// for the encoded bytes, reused from call to call. Throws an Error "cannot
// write 'TARGET': REASON" when it cannot, leaving nothing under `target`
// and no temporary.
void write_image_file(std::unique_ptr<OIIO::ImageOutput> out, const std::filesystem::path& target,
                      const OIIO::ImageSpec& spec, const std::function<bool(OIIO::ImageOutput&)>& write_pixels,
                      std::vector<unsigned char>& encoded, const ImageFileHooks& hooks = {});

}  // namespace peabody
