#include "render/image_output.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include <OpenColorIO/OpenColorIO.h>
#include <OpenImageIO/hash.h>
#include <OpenImageIO/imageio.h>
#include <fmt/format.h>

#include "core/error.h"
#include "render/atomic_file.h"
#include "render/color_management.h"
#include "render/exr_compression.h"
#include "render/fault_point.h"
#include "render/image_file.h"

namespace fs = std::filesystem;

namespace peabody {

namespace {

std::string lower_extension(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext;
}

bool is_exr(const std::string& path) { return lower_extension(path) == ".exr" || lower_extension(path) == ".sxr"; }

struct Channels {
    std::vector<std::string> names;
    std::vector<OIIO::TypeDesc> formats;
    std::vector<const float*> sources;  // per channel: first value
    std::vector<size_t> strides;        // per channel: floats between pixels
    void add(std::string name, OIIO::TypeDesc format, const float* first, size_t stride) {
        names.push_back(std::move(name));
        formats.push_back(format);
        sources.push_back(first);
        strides.push_back(stride);
    }
};

Channels exr_channels(const Film& film, bool float_exr) {
    const OIIO::TypeDesc color = float_exr ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::HALF;
    // Depth and ids stay 32-bit float whatever the colour precision: half
    // holds integers exactly only to 2048 and depths to 3 digits.
    const OIIO::TypeDesc data = OIIO::TypeDesc::FLOAT;
    Channels ch;
    const char* rgba[] = {"R", "G", "B", "A"};
    for (int c = 0; c < 4; ++c) ch.add(rgba[c], color, film.rgba.data() + c, 4);
    const char* rgb[] = {"R", "G", "B"};
    const char* xyz[] = {"X", "Y", "Z"};
    if (film.aovs.z) ch.add("Z", data, film.z.data(), 1);
    if (film.aovs.normal)
        for (int c = 0; c < 3; ++c) ch.add(fmt::format("N.{}", xyz[c]), color, film.normal.data() + c, 3);
    if (film.aovs.albedo)
        for (int c = 0; c < 3; ++c) ch.add(fmt::format("albedo.{}", rgb[c]), color, film.albedo.data() + c, 3);
    if (film.aovs.ids) {
        ch.add("segment_id", data, film.segment_id.data(), 1);
        ch.add("figure_id", data, film.figure_id.data(), 1);
    }
    if (film.aovs.ambient)
        for (int c = 0; c < 3; ++c) ch.add(fmt::format("ambient.{}", rgb[c]), color, film.ambient.data() + c, 3);
    if (film.aovs.unlit)
        for (int c = 0; c < 3; ++c) ch.add(fmt::format("unlit.{}", rgb[c]), color, film.unlit.data() + c, 3);
    if (film.aovs.lights) {
        const size_t n = film.light_names.size();
        for (size_t l = 0; l < n; ++l)
            for (int c = 0; c < 3; ++c)
                ch.add(fmt::format("light.{}.{}", film.light_names[l], rgb[c]), color, film.lights.data() + 3 * l + c, 3 * n);
    }
    return ch;
}

std::string join_names(const std::vector<std::string>& names) {
    std::string s;
    for (size_t i = 0; i < names.size(); ++i) s += fmt::format("{}{}={}", i ? ";" : "", i + 1, names[i]);
    return s;
}

void add_metadata(OIIO::ImageSpec& spec, const ImageMetadata& meta, const std::string& colorspace, bool exr) {
    // A PNG holds text only (OpenImageIO's writer drops other attributes):
    // there the numbers are written as text, as they print.
    auto number = [&](const char* name, auto value) {
        if (exr) spec.attribute(name, value);
        else spec.attribute(name, fmt::format("{}", value));
    };
    spec.attribute("Software", meta.software);
    if (meta.stamped) {
        spec.attribute("DateTime", meta.date_time);
        number("peabody:render_time", static_cast<float>(meta.render_seconds));
    } else if (exr) {
        // OIIO's EXR writer stamps capDate with the current time unless
        // DateTime is given; an empty one keeps identical renders identical.
        spec.attribute("DateTime", "");
    }
    spec.attribute("peabody:scene", meta.scene);
    spec.attribute("peabody:camera", meta.camera);
    number("peabody:frame", meta.frame);
    number("peabody:spp", meta.spp);
    number("peabody:time", static_cast<float>(meta.time));  // seconds: frame / fps
    number("peabody:fps", static_cast<float>(meta.fps));
    Imath::M44f w2c(meta.world_to_camera), w2n(meta.world_to_ndc);
    spec.attribute("worldToCamera", OIIO::TypeMatrix44, &w2c);
    spec.attribute("worldToNDC", OIIO::TypeMatrix44, &w2n);
    spec.attribute("oiio:ColorSpace", colorspace);
    spec.attribute("peabody:segment_ids", join_names(meta.segment_names));
    spec.attribute("peabody:figure_ids", join_names(meta.figure_names));
    spec.attribute("peabody:lights", lights_to_text(meta.lights));
    if (!meta.fingerprint.empty()) spec.attribute("peabody:fingerprint", meta.fingerprint);
}

using Output = std::unique_ptr<OIIO::ImageOutput>;

// The attributes the digest covers besides the pixels: every text
// attribute peabody writes, which both formats keep as they were written,
// and in an OpenEXR, which keeps each attribute's type, the numbers too (a
// PNG holds text only).
constexpr const char* kDigestedText[] = {"Software",           "peabody:scene",      "peabody:camera",
                                         "peabody:segment_ids", "peabody:figure_ids", "peabody:lights",
                                         "peabody:fingerprint"};
constexpr const char* kDigestedExrNumbers[] = {"peabody:frame", "peabody:spp",   "peabody:time",
                                               "peabody:fps",   "worldToCamera", "worldToNDC"};

// The digest of a frame as its file holds it (peabody:digest), which --resume
// compares with the one the file records: the frame's number (which a PNG
// does not otherwise hold), the attributes above and the pixels as stored
// (native: each channel in its own format, interleaved). So a frame whose
// bytes were cut short or changed, or the file of another frame copied under
// this one's name, is rendered again, even where its format decodes it
// without an error (an EXR has no checksum). Channel by channel in name
// order: OpenEXR stores channels sorted by name and gives them back in
// another order than they were written in.
//
// `hashed` is the caller's buffer for what is hashed, reused from call to call.
std::string frame_digest(const OIIO::ImageSpec& spec, const unsigned char* native, int frame, bool exr,
                         std::vector<unsigned char>& hashed) {
    std::string head = fmt::format("frame={}\n", frame);
    for (const char* key : kDigestedText) {
        const OIIO::ParamValue* p = spec.find_attribute(key, OIIO::TypeDesc::STRING);
        head += p ? fmt::format("{}={}\n", key, p->get_string()) : fmt::format("{} missing\n", key);
    }
    if (exr)
        for (const char* key : kDigestedExrNumbers) {
            const OIIO::ParamValue* p = spec.find_attribute(key);
            if (!p) {
                head += fmt::format("{} missing\n", key);
                continue;
            }
            const auto* bytes = static_cast<const unsigned char*>(p->data());
            head += fmt::format("{}:{}:", key, p->type().c_str());
            head.append(reinterpret_cast<const char*>(bytes), p->type().size() * static_cast<size_t>(p->nvalues()));
            head += "\n";
        }
    const size_t nch = static_cast<size_t>(spec.nchannels);
    const size_t pixels = static_cast<size_t>(spec.width) * spec.height * std::max(spec.depth, 1);
    const size_t pixel_bytes = spec.pixel_bytes(true);
    std::vector<size_t> offset(nch, 0), order(nch);
    for (size_t c = 1; c < nch; ++c) offset[c] = offset[c - 1] + spec.channelformat(static_cast<int>(c - 1)).size();
    for (size_t c = 0; c < nch; ++c) order[c] = c;
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return spec.channel_name(a) < spec.channel_name(b); });
    std::vector<std::string> labels(nch);  // "NAME:FORMAT:" before each channel's values
    size_t total = head.size() + pixels * pixel_bytes;
    for (size_t c = 0; c < nch; ++c) {
        labels[c] = fmt::format("{}:{}:", spec.channel_name(static_cast<int>(c)),
                                spec.channelformat(static_cast<int>(c)).c_str());
        total += labels[c].size();
    }
    // Sized once and written in place: resizing a reused buffer to the size
    // it had costs nothing.
    hashed.resize(total);
    unsigned char* at = std::copy(head.begin(), head.end(), hashed.data());
    for (size_t c : order) {
        at = std::copy(labels[c].begin(), labels[c].end(), at);
        const size_t size = spec.channelformat(static_cast<int>(c)).size();
        const unsigned char* v = native + offset[c];
        for (size_t p = 0; p < pixels; ++p, v += pixel_bytes, at += size) std::memcpy(at, v, size);
    }
    return fmt::format("{:016x}", OIIO::farmhash::Fingerprint64(reinterpret_cast<const char*>(hashed.data()), hashed.size()));
}

// `pixels` (float, interleaved) into `native` in the file's own channel
// formats, converted by OIIO as write_image would convert them.
void to_native(const OIIO::ImageSpec& spec, const std::vector<float>& pixels, std::vector<unsigned char>& native) {
    const size_t nch = static_cast<size_t>(spec.nchannels);
    const size_t pixel_bytes = spec.pixel_bytes(true);
    native.resize(pixel_bytes * spec.width * spec.height);
    size_t offset = 0;
    for (size_t c = 0; c < nch; ++c) {
        const OIIO::TypeDesc format = spec.channelformat(static_cast<int>(c));
        const OIIO::stride_t float_x = static_cast<OIIO::stride_t>(nch * sizeof(float));
        const OIIO::stride_t native_x = static_cast<OIIO::stride_t>(pixel_bytes);
        OIIO::convert_image(1, spec.width, spec.height, 1, pixels.data() + c, OIIO::TypeDesc::FLOAT, float_x,
                            float_x * spec.width, OIIO::AutoStride, native.data() + offset, format, native_x,
                            native_x * spec.width, OIIO::AutoStride);
        offset += format.size();
    }
}

}  // namespace

// What a write converts a film through, kept from one write to the next: a
// frame's buffers are megabytes, and on Linux fresh ones come from the
// kernel page by page (a page fault each), which cost more than the
// conversions themselves.
struct WriteBuffers {
    std::vector<float> rgb, pixels, rgba;
    std::vector<unsigned char> native, digest, encoded;
};

namespace {

void write_pixels(const fs::path& target, Output out, OIIO::ImageSpec spec, const std::vector<float>& pixels,
                  WriteBuffers& buffers) {
    std::vector<unsigned char>& native = buffers.native;
    to_native(spec, pixels, native);
    // The frame the metadata names: the digest's, and the test hooks'
    // (fault_point.h).
    const int frame = spec.get_int_attribute("peabody:frame", 0);
    spec.attribute("peabody:digest", frame_digest(spec, native.data(), frame, std::string(out->format_name()) == "openexr",
                                                  buffers.digest));
    // One format for every channel is given as such: OIIO's GIF writer, for
    // one, cannot convert from "the file's own formats".
    const OIIO::TypeDesc given = spec.channelformats.empty() ? spec.format : OIIO::TypeUnknown;
    write_image_file(
        std::move(out), target, spec, [&](OIIO::ImageOutput& o) { return o.write_image(given, native.data()); },
        buffers.encoded,
        ImageFileHooks{[frame] { fault_point("mid-write", frame); }, [frame] { fault_point("before-rename", frame); }});
}

void write_scene_linear(const fs::path& target, Output out, const Film& film, const ImageMetadata& meta,
                        const ImageOptions& options, WriteBuffers& buffers) {
    Channels ch;
    if (is_exr(target.string())) {
        ch = exr_channels(film, options.float_exr);
    } else {
        const char* rgba[] = {"R", "G", "B", "A"};
        for (int c = 0; c < 4; ++c) ch.add(rgba[c], OIIO::TypeDesc::FLOAT, film.rgba.data() + c, 4);
    }
    size_t nch = ch.names.size();
    if (!out->supports("alpha") && !is_exr(target.string())) nch = 3;
    OIIO::ImageSpec spec(film.width, film.height, static_cast<int>(nch), OIIO::TypeDesc::FLOAT);
    ch.names.resize(nch);
    ch.formats.resize(nch);
    spec.channelnames = ch.names;
    if (is_exr(target.string())) {
        spec.format = options.float_exr ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::HALF;
        spec.channelformats = ch.formats;
        spec.attribute("compression", options.compression);
    }
    spec.alpha_channel = nch > 3 ? 3 : -1;
    spec.z_channel = -1;
    add_metadata(spec, meta, "Linear Rec.709 (sRGB)", is_exr(target.string()));
    std::vector<float>& pixels = buffers.pixels;
    pixels.resize(film.pixels() * nch);
    for (size_t p = 0; p < film.pixels(); ++p)
        for (size_t c = 0; c < nch; ++c) pixels[p * nch + c] = ch.sources[c][p * ch.strides[c]];
    write_pixels(target, std::move(out), spec, pixels, buffers);
}

// Adds the metadata of a display-referred file, given the colour space its
// pixels are encoded in.
using DisplayMetadata = std::function<void(OIIO::ImageSpec& spec, const std::string& encoding)>;

// `rgba`: width * height premultiplied scene-linear pixels.
void write_display(const fs::path& target, Output out, int width, int height, const float* rgba,
                   const DisplayMetadata& add_meta, const ImageOptions& options, WriteBuffers& buffers) {
    std::string encoding;
    OCIO::ConstCPUProcessorRcPtr proc = display_processor(options.display, options.view, &encoding);
    const bool alpha = out->supports("alpha");
    // The display transform is not linear, so it applies to the colour
    // itself: un-premultiply first, and tell OIIO the alpha is unassociated.
    // Without alpha the image is the render over black: premultiplied colour.
    const size_t n = static_cast<size_t>(width) * height;
    std::vector<float>& rgb = buffers.rgb;
    rgb.resize(n * 3);
    for (size_t p = 0; p < n; ++p) {
        const float a = rgba[4 * p + 3];
        const float k = alpha && a > 0 ? 1.0f / a : 1.0f;
        for (int c = 0; c < 3; ++c) rgb[3 * p + c] = rgba[4 * p + c] * k;
    }
    try {
        OCIO::PackedImageDesc desc(rgb.data(), static_cast<long>(width), static_cast<long>(height), 3);
        proc->apply(desc);
    } catch (const OCIO::Exception& e) {
        throw Error(fmt::format("OpenColorIO: {}", e.what()));
    }
    const int nch = alpha ? 4 : 3;
    std::vector<float>& pixels = buffers.pixels;
    pixels.resize(n * nch);
    for (size_t p = 0; p < n; ++p) {
        for (int c = 0; c < 3; ++c) pixels[p * nch + c] = std::clamp(rgb[3 * p + c], 0.0f, 1.0f);
        if (alpha) pixels[p * nch + 3] = std::clamp(rgba[4 * p + 3], 0.0f, 1.0f);
    }
    OIIO::ImageSpec spec(width, height, nch, OIIO::TypeDesc::UINT8);
    if (alpha) spec.attribute("oiio:UnassociatedAlpha", 1);
    add_meta(spec, encoding);
    write_pixels(target, std::move(out), spec, pixels, buffers);
}

}  // namespace

bool holds_layers(const std::string& path) { return is_exr(path); }

bool is_scene_linear_format(const std::string& path) {
    const std::string ext = lower_extension(path);
    return ext == ".exr" || ext == ".sxr" || ext == ".hdr";
}

void check_image_output(const std::string& path, const ImageOptions& options) {
    auto out = OIIO::ImageOutput::create(path);
    if (!out) {
        OIIO::geterror();  // clear it
        throw input_error(
            fmt::format("'{}': no image format is known for the extension '{}'", path, lower_extension(path)));
    }
    // OpenImageIO's writers that make no image file of a render: they
    // would fail on every frame (or print it), so they are refused here.
    const std::string format = out->format_name();
    if (format == "null" || format == "term" || format == "zfile")
        throw input_error(fmt::format("'{}': the '{}' format {}; write .exr, .png, .tif, .jpg or another image format",
                                      path, format,
                                      format == "null"    ? "writes nothing"
                                      : format == "term" ? "prints to the terminal instead of writing a file"
                                                         : "holds one depth channel, not a colour image"));
    if (is_exr(path) &&
        std::find(kExrCompressions.begin(), kExrCompressions.end(), options.compression) == kExrCompressions.end()) {
        std::string known;
        for (std::string_view c : kExrCompressions) known += fmt::format("{}{}", known.empty() ? "" : " ", c);
        throw input_error(fmt::format("unknown EXR compression '{}' (known: {})", options.compression, known));
    }
    // A display or view asked for is checked even when no output uses it:
    // a typo should not pass silently.
    if (!is_scene_linear_format(path) || !options.display.empty() || !options.view.empty())
        display_processor(options.display, options.view);
}

ImageWriter::ImageWriter(ImageOptions options) : options_(std::move(options)), buffers_(std::make_unique<WriteBuffers>()) {}

ImageWriter::~ImageWriter() = default;

void ImageWriter::write(const std::string& path, const Film& film, const ImageMetadata& meta) {
    const ImageOptions& options = options_;
    const fs::path target(path);
    create_parent_folder(target);
    // One ImageOutput per file: it says what the format supports, then writes.
    Output out = OIIO::ImageOutput::create(path);
    if (!out) throw Error(fmt::format("cannot write '{}': {}", path, OIIO::geterror()));
    if (is_scene_linear_format(path))
        return write_scene_linear(target, std::move(out), film, meta, options, *buffers_);
    write_display(
        target, std::move(out), film.width, film.height, film.rgba.data(),
        [&](OIIO::ImageSpec& spec, const std::string& encoding) { add_metadata(spec, meta, encoding, false); },
        options, *buffers_);
}

void write_image(const std::string& path, const Film& film, const ImageMetadata& meta, const ImageOptions& options) {
    ImageWriter(options).write(path, film, meta);
}

bool image_complete(const std::string& path, int frame, int width, int height, const std::string& fingerprint) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec) || fs::file_size(path, ec) == 0 || ec) return false;
    // The pixels as stored: without this hint OIIO premultiplies a PNG's
    // (unassociated) alpha into its colour on reading.
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open(path, &config);
    if (!in) {
        OIIO::geterror();  // clear it
        return false;
    }
    const OIIO::ImageSpec spec = in->spec();
    if (spec.width != width || spec.height != height || spec.get_string_attribute("peabody:fingerprint") != fingerprint)
        return false;
    // The whole image decoded, and its frame, metadata and pixels the ones
    // it was written with.
    const std::string recorded = spec.get_string_attribute("peabody:digest");
    if (recorded.empty()) return false;
    std::vector<unsigned char> native(spec.image_bytes(true));
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeUnknown, native.data())) {
        in->geterror();  // clear it
        return false;
    }
    std::vector<unsigned char> hashed;
    return frame_digest(spec, native.data(), frame, std::string(in->format_name()) == "openexr", hashed) == recorded;
}

struct ImageHeader {
    OIIO::ImageSpec spec;
};

LayeredImage read_layered_image(const std::string& path, bool header_only) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) {
        std::string why = OIIO::geterror();
        throw Error(fmt::format("cannot read '{}': {}", path, why.empty() ? "unknown error" : why));
    }
    if (std::string(in->format_name()) != "openexr")
        throw Error(fmt::format("'{}' is a {} image, not OpenEXR: only an EXR holds the layers to recombine", path,
                                in->format_name()));
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.deep) throw Error(fmt::format("'{}' is a deep image; only flat ones can be recombined", path));
    // Rewriting the file keeps one part; a second one would be lost.
    if (in->seek_subimage(1, 0)) throw Error(fmt::format("'{}' has more than one part; peabody writes one", path));
    auto header = std::make_shared<ImageHeader>();
    header->spec = spec;
    LayeredImage image;
    image.width = spec.width;
    image.height = spec.height;
    image.channels = spec.channelnames;
    image.header = header;
    if (header_only) return image;
    const size_t nch = static_cast<size_t>(spec.nchannels);
    image.pixels.resize(image.pixel_count() * nch);
    if (!in->seek_subimage(0, 0) ||
        !in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, image.pixels.data())) {
        std::string why = in->geterror();
        throw Error(fmt::format("cannot read '{}': {}", path, why.empty() ? "unknown error" : why));
    }
    return image;
}

std::string string_attribute(const LayeredImage& image, const std::string& name) {
    for (auto it = image.replaced_strings.rbegin(); it != image.replaced_strings.rend(); ++it)
        if (it->first == name) return it->second;
    if (!image.header) return {};
    const OIIO::ParamValue* p = image.header->spec.find_attribute(name, OIIO::TypeDesc::STRING);
    return p ? std::string(p->get_string()) : std::string();
}

namespace {

// The attributes a display-referred file of a relit image carries: what
// write_image gives a PNG (add_metadata), taken from the EXR's header.
bool display_attribute(const std::string& name) {
    return name == "Software" || name == "worldToCamera" || name == "worldToNDC" || name == "DateTime" ||
           name.rfind("peabody:", 0) == 0;
}

}  // namespace

void check_layered_output(const std::string& path, const ImageOptions& options) {
    if (is_scene_linear_format(path) && !is_exr(path))
        throw input_error(
            fmt::format("'{}': a recombined image is written as OpenEXR (every layer) or display-referred (.png, .jpg, "
                        ".tif), not {}",
                        path, lower_extension(path)));
    check_image_output(path, options);
}

void write_layered_image(const std::string& path, const LayeredImage& image, const ImageOptions& options) {
    const size_t nch = image.channels.size();
    if (!image.header || image.pixels.size() != image.pixel_count() * nch)
        throw Error(fmt::format("cannot write '{}': the image has no pixels", path));
    check_layered_output(path, options);
    const fs::path target(path);
    create_parent_folder(target);
    Output out = OIIO::ImageOutput::create(path);
    if (!out) throw Error(fmt::format("cannot write '{}': {}", path, OIIO::geterror()));
    WriteBuffers buffers;
    if (is_exr(path)) {
        OIIO::ImageSpec spec = image.header->spec;
        for (const auto& [name, value] : image.replaced_strings) spec.attribute(name, value);
        // As in add_metadata: without a DateTime OIIO stamps capDate with the
        // current time, and identical inputs would give different files.
        if (!spec.find_attribute("DateTime")) spec.attribute("DateTime", "");
        return write_pixels(target, std::move(out), spec, image.pixels, buffers);
    }
    const OIIO::ImageSpec& in = image.header->spec;
    const int r = in.channelindex("R"), g = in.channelindex("G"), b = in.channelindex("B");
    const int a = in.alpha_channel >= 0 ? in.alpha_channel : in.channelindex("A");
    if (r < 0 || g < 0 || b < 0)
        throw Error(fmt::format("cannot write '{}': the image has no R, G and B channels", path));
    const size_t n = image.pixel_count();
    std::vector<float>& rgba = buffers.rgba;
    rgba.resize(n * 4);
    for (size_t p = 0; p < n; ++p) {
        const float* px = &image.pixels[p * nch];
        rgba[4 * p] = px[r];
        rgba[4 * p + 1] = px[g];
        rgba[4 * p + 2] = px[b];
        rgba[4 * p + 3] = a >= 0 ? px[a] : 1.0f;
    }
    write_display(
        target, std::move(out), image.width, image.height, rgba.data(),
        [&](OIIO::ImageSpec& spec, const std::string& encoding) {
            for (const OIIO::ParamValue& p : in.extra_attribs) {
                const std::string name = p.name().string();
                // An unstamped EXR's empty DateTime means "no date", which a
                // PNG says by having none.
                if (name == "DateTime" && p.get_string().empty()) continue;
                if (display_attribute(name)) spec.attribute(name, p.type(), p.data());
            }
            for (const auto& [name, value] : image.replaced_strings) spec.attribute(name, value);
            spec.attribute("oiio:ColorSpace", encoding);
        },
        options, buffers);
}

std::string describe_displays() {
    try {
        ColorConfig cc = load_color_config();
        return fmt::format("{}: {}", cc.origin, display_list(cc.config));
    } catch (const OCIO::Exception& e) {
        return fmt::format("OpenColorIO: {}", e.what());
    }
}

size_t remove_stale_temporaries(const std::vector<std::string>& paths) {
    // The output names by folder, so each folder is listed once however many
    // frames a run has.
    std::map<fs::path, std::set<std::string>> names_by_folder;
    for (const std::string& path : paths) {
        const fs::path target(path);
        names_by_folder[target.has_parent_path() ? target.parent_path() : fs::path(".")].insert(
            target.filename().string());
    }
    const std::string host = "." + host_name() + ".";
    size_t removed = 0;
    for (const auto& [dir, names] : names_by_folder) {
        std::error_code ec;
        for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
            // ".NAME.HOST.PID.tmp", split from the right: NAME may hold dots.
            const std::string entry = it->path().filename().string();
            if (entry.size() < 6 || entry[0] != '.' || entry.compare(entry.size() - 4, 4, ".tmp") != 0) continue;
            const std::string stem = entry.substr(1, entry.size() - 5);  // NAME.HOST.PID
            const size_t pid_dot = stem.rfind('.');
            if (pid_dot == std::string::npos) continue;
            const size_t host_at = stem.rfind(host, pid_dot);
            if (host_at == std::string::npos || host_at + host.size() != pid_dot + 1) continue;
            if (!names.count(stem.substr(0, host_at))) continue;
            const std::string pid_text = stem.substr(pid_dot + 1);
            char* end_ptr = nullptr;
            const long pid = std::strtol(pid_text.c_str(), &end_ptr, 10);
            if (pid_text.empty() || pid <= 0 || *end_ptr != '\0') continue;
            // Another live process on this host may be writing it right now.
            if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
            std::error_code ignored;
            if (fs::remove(it->path(), ignored)) ++removed;
        }
    }
    return removed;
}

}  // namespace peabody
