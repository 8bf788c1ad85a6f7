// Writing a film to image files: the only file that talks to OpenImageIO and
// OpenColorIO.
//
// Scene-linear formats (OpenEXR, Radiance HDR) get the film's linear
// values; EXR also gets every AOV layer in one part. Any other format OIIO
// writes (PNG, JPEG, TIFF, ...) is display-referred: the colours go through
// an OpenColorIO display/view transform from the scene_linear role, on
// un-premultiplied colour, then are quantised to 8 bits. The config is $OCIO's
// when set, else the one compiled into peabody (src/render/ocio/config.ocio).
//
// Every file is written to a temporary name in its target folder and renamed
// into place, so a crash or a full disk never leaves a truncated image under
// the output name. What cannot be read or written throws an Error
// (core/error.h), its message naming the file.
#pragma once

#include <Imath/ImathMatrix.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "render/film.h"
#include "render/light_record.h"

namespace peabody {

struct ImageMetadata {
    std::string software;  // "peabody <version>"
    std::string scene;     // path of the environment
    std::string camera;    // camera name, "auto" or "command line"
    int frame = 1;
    double time = 0, fps = 0;  // the frame's time in seconds, at fps frames per second
    int spp = 0;
    Imath::M44d world_to_camera, world_to_ndc;
    // Recorded only when stamped (render --stamp): these two change between
    // identical renders, and without them identical renders give
    // byte-identical files.
    bool stamped = false;
    std::string date_time;  // "YYYY:MM:DD HH:MM:SS", local time
    double render_seconds = 0;
    std::vector<std::string> segment_names;  // by segment_id - 1, "figure.segment"
    std::vector<std::string> figure_names;   // by figure_id - 1
    std::vector<LightRecord> lights;         // peabody:lights: the colours each light layer was rendered with
    // peabody:fingerprint, when not empty: a digest of everything the image
    // depends on besides the frame (the settings and the scene's files), so
    // that --resume keeps only frames rendered exactly so.
    std::string fingerprint;
};

struct ImageOptions {
    bool float_exr = false;              // 32-bit float instead of half
    std::string compression = "zip";     // EXR compression
    std::string display, view;           // empty: the config's defaults
};

// Whether `path`'s extension names a scene-linear format.
bool is_scene_linear_format(const std::string& path);

// Whether the format of `path` holds layers besides RGBA (OpenEXR: .exr,
// .sxr), so that a film's AOVs are written to it.
bool holds_layers(const std::string& path);

// Checks, before any rendering, that `path` can be written: OIIO knows its
// format, the display and view exist, the compression is known. Throws an
// input Error saying what is wrong.
void check_image_output(const std::string& path, const ImageOptions& options);

// Writes films to image files with `options`, keeping its conversion
// buffers from one write to the next (a sequence's frames). One write at a
// time: a writer is not to be shared between threads.
struct WriteBuffers;
class ImageWriter {
public:
    explicit ImageWriter(ImageOptions options);
    ~ImageWriter();
    ImageWriter(const ImageWriter&) = delete;
    ImageWriter& operator=(const ImageWriter&) = delete;

    // Writes `film` to `path`. Throws an Error ("cannot write 'PATH':
    // REASON") when it cannot, and leaves nothing under `path` then.
    void write(const std::string& path, const Film& film, const ImageMetadata& meta);

private:
    ImageOptions options_;
    std::unique_ptr<WriteBuffers> buffers_;
};

// One film written by a writer of its own (ImageWriter::write).
void write_image(const std::string& path, const Film& film, const ImageMetadata& meta, const ImageOptions& options);

// Whether `path` holds frame `frame` at that size, whose peabody:fingerprint
// is `fingerprint` and which decodes whole to the digest it records
// (peabody:digest: of the frame's number, the metadata peabody writes and
// the pixels): what --resume takes as a finished frame. Writes are atomic,
// but a file can still be cut short or changed after (a full disk on another
// writer, a copy that broke off, another frame's file copied in its place);
// an image of another resolution or frame, rendered with other settings or
// from another scene, by another version, of a format that holds no such
// attributes, or whose pixels or metadata differ from those it was written
// with is not.
bool image_complete(const std::string& path, int frame, int width, int height, const std::string& fingerprint);

// Removes the temporary files killed writers of `paths` left on this host
// (".NAME.HOST.PID.tmp" whose process is gone), listing each folder once;
// another host's, or a live process's, are left alone. Returns how many were
// removed.
size_t remove_stale_temporaries(const std::vector<std::string>& paths);

// An OpenEXR image read whole, to be changed and written again (relighting):
// every channel as float, interleaved, and the file's header (every
// attribute, each channel's type, the compression) kept as it was, so that
// writing it back changes only what the caller changed.
struct ImageHeader;  // the header as OpenImageIO read it
struct LayeredImage {
    int width = 0, height = 0;
    std::vector<std::string> channels;
    std::vector<float> pixels;  // channels.size() per pixel, row by row from the top; empty after a header-only read
    std::shared_ptr<const ImageHeader> header;
    // String attributes to write instead of the header's (e.g. peabody:lights).
    std::vector<std::pair<std::string, std::string>> replaced_strings;
    size_t pixel_count() const { return static_cast<size_t>(width) * height; }
};

// Reads `path`'s header, and its pixels too unless `header_only`. The image
// must be one scanline or tiled part, not deep: throws an Error when it is
// not, or cannot be read.
LayeredImage read_layered_image(const std::string& path, bool header_only);

// A string attribute of the image's header (after replaced_strings); empty
// when it has none.
std::string string_attribute(const LayeredImage& image, const std::string& name);

// check_image_output for write_layered_image: also refuses scene-linear
// formats other than OpenEXR, which would drop the layers.
void check_layered_output(const std::string& path, const ImageOptions& options);

// Writes `image` to `path`, atomically like write_image. OpenEXR (.exr,
// .sxr): every channel in its original type, with the header's attributes.
// A display-referred format: R, G, B, A through the OpenColorIO display/view
// of `options`, exactly as write_image writes a film, with the header's
// Software, peabody:* and world-to-camera attributes. Other scene-linear
// formats are refused. Throws an Error when it cannot write, as write_image.
void write_layered_image(const std::string& path, const LayeredImage& image, const ImageOptions& options);

// The displays and views of the active config, for --help and errors.
std::string describe_displays();

}  // namespace peabody
