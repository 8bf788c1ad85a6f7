#include "render/image_output.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include <OpenColorIO/OpenColorIO.h>
#include <OpenImageIO/imageio.h>
#include <fmt/format.h>

#include "render/color_management.h"

namespace fs = std::filesystem;

namespace peabody {

namespace {

std::string lower_extension(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext;
}

bool is_exr(const std::string& path) { return lower_extension(path) == ".exr" || lower_extension(path) == ".sxr"; }

const std::vector<std::string> kCompressions{"none", "rle", "zips", "zip", "piz", "pxr24", "b44", "b44a", "dwaa", "dwab"};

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
    spec.attribute("Software", meta.software);
    if (meta.stamped) {
        spec.attribute("DateTime", meta.date_time);
        spec.attribute("peabody:render_time", static_cast<float>(meta.render_seconds));
    } else if (exr) {
        // OIIO's EXR writer stamps capDate with the current time unless
        // DateTime is given; an empty one keeps identical renders identical.
        spec.attribute("DateTime", "");
    }
    spec.attribute("peabody:scene", meta.scene);
    spec.attribute("peabody:camera", meta.camera);
    spec.attribute("peabody:frame", meta.frame);
    spec.attribute("peabody:spp", meta.spp);
    spec.attribute("peabody:time", static_cast<float>(meta.time));  // seconds: frame / fps
    spec.attribute("peabody:fps", static_cast<float>(meta.fps));
    Imath::M44f w2c(meta.world_to_camera), w2n(meta.world_to_ndc);
    spec.attribute("worldToCamera", OIIO::TypeMatrix44, &w2c);
    spec.attribute("worldToNDC", OIIO::TypeMatrix44, &w2n);
    spec.attribute("oiio:ColorSpace", colorspace);
    spec.attribute("peabody:segment_ids", join_names(meta.segment_names));
    spec.attribute("peabody:figure_ids", join_names(meta.figure_names));
}

fs::path temporary_path(const fs::path& target) {
    // Same folder, so the final rename never crosses file systems; a hidden
    // name that no output pattern matches.
    return target.parent_path() / fmt::format(".{}.{}.tmp", target.filename().string(), static_cast<long>(getpid()));
}

using Output = std::unique_ptr<OIIO::ImageOutput>;

std::string write_pixels(const fs::path& target, Output out, OIIO::ImageSpec spec, const std::vector<float>& pixels) {
    const fs::path temp = temporary_path(target);
    bool ok = out->open(temp.string(), spec) && out->write_image(OIIO::TypeDesc::FLOAT, pixels.data()) && out->close();
    if (!ok) {
        std::string error = out->geterror();
        out.reset();
        std::error_code ignored;
        fs::remove(temp, ignored);
        return fmt::format("cannot write '{}': {}", target.string(), error.empty() ? "unknown error" : error);
    }
    out.reset();
    std::error_code ec;
    fs::rename(temp, target, ec);
    if (ec) {
        std::error_code ignored;
        fs::remove(temp, ignored);
        return fmt::format("cannot write '{}': {}", target.string(), ec.message());
    }
    return {};
}

std::string write_scene_linear(const fs::path& target, Output out, const Film& film, const ImageMetadata& meta,
                               const ImageOptions& options) {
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
    std::vector<float> pixels(film.pixels() * nch);
    for (size_t p = 0; p < film.pixels(); ++p)
        for (size_t c = 0; c < nch; ++c) pixels[p * nch + c] = ch.sources[c][p * ch.strides[c]];
    return write_pixels(target, std::move(out), spec, pixels);
}

std::string write_display(const fs::path& target, Output out, const Film& film, const ImageMetadata& meta,
                          const ImageOptions& options) {
    std::string error, encoding;
    OCIO::ConstCPUProcessorRcPtr proc = display_processor(options.display, options.view, error, &encoding);
    if (!proc) return error;
    const bool alpha = out->supports("alpha");
    // The display transform is not linear, so it applies to the colour
    // itself: un-premultiply first, and tell OIIO the alpha is unassociated.
    // Without alpha the image is the render over black: premultiplied colour.
    const size_t n = film.pixels();
    std::vector<float> rgb(n * 3);
    for (size_t p = 0; p < n; ++p) {
        const float a = film.rgba[4 * p + 3];
        const float k = alpha && a > 0 ? 1.0f / a : 1.0f;
        for (int c = 0; c < 3; ++c) rgb[3 * p + c] = film.rgba[4 * p + c] * k;
    }
    try {
        OCIO::PackedImageDesc desc(rgb.data(), static_cast<long>(film.width), static_cast<long>(film.height), 3);
        proc->apply(desc);
    } catch (const OCIO::Exception& e) {
        return fmt::format("OpenColorIO: {}", e.what());
    }
    const int nch = alpha ? 4 : 3;
    std::vector<float> pixels(n * nch);
    for (size_t p = 0; p < n; ++p) {
        for (int c = 0; c < 3; ++c) pixels[p * nch + c] = std::clamp(rgb[3 * p + c], 0.0f, 1.0f);
        if (alpha) pixels[p * nch + 3] = std::clamp(film.rgba[4 * p + 3], 0.0f, 1.0f);
    }
    OIIO::ImageSpec spec(film.width, film.height, nch, OIIO::TypeDesc::UINT8);
    if (alpha) spec.attribute("oiio:UnassociatedAlpha", 1);
    add_metadata(spec, meta, encoding, false);
    return write_pixels(target, std::move(out), spec, pixels);
}

}  // namespace

bool is_scene_linear_format(const std::string& path) {
    const std::string ext = lower_extension(path);
    return ext == ".exr" || ext == ".sxr" || ext == ".hdr";
}

std::string check_image_output(const std::string& path, const ImageOptions& options) {
    auto out = OIIO::ImageOutput::create(path);
    if (!out) {
        OIIO::geterror();  // clear it
        return fmt::format("'{}': no image format is known for the extension '{}'", path, lower_extension(path));
    }
    if (is_exr(path) && std::find(kCompressions.begin(), kCompressions.end(), options.compression) == kCompressions.end())
        return fmt::format("unknown EXR compression '{}' (known: none rle zips zip piz pxr24 b44 b44a dwaa dwab)",
                           options.compression);
    // A display or view asked for is checked even when no output uses it:
    // a typo should not pass silently.
    if (!is_scene_linear_format(path) || !options.display.empty() || !options.view.empty()) {
        std::string error;
        if (!display_processor(options.display, options.view, error)) return error;
    }
    return {};
}

std::string write_image(const std::string& path, const Film& film, const ImageMetadata& meta,
                        const ImageOptions& options) {
    const fs::path target(path);
    if (target.has_parent_path()) {
        std::error_code ec;
        fs::create_directories(target.parent_path(), ec);
        if (ec)
            return fmt::format("cannot write '{}': cannot create the folder '{}': {}", path, target.parent_path().string(),
                               ec.message());
    }
    // One ImageOutput per file: it says what the format supports, then writes.
    Output out = OIIO::ImageOutput::create(path);
    if (!out) return fmt::format("cannot write '{}': {}", path, OIIO::geterror());
    return is_scene_linear_format(path) ? write_scene_linear(target, std::move(out), film, meta, options)
                                        : write_display(target, std::move(out), film, meta, options);
}

bool image_complete(const std::string& path, int width, int height) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec) || fs::file_size(path, ec) == 0 || ec) return false;
    auto in = OIIO::ImageInput::open(path);
    if (!in) {
        OIIO::geterror();  // clear it
        return false;
    }
    const OIIO::ImageSpec& spec = in->spec();
    return spec.width == width && spec.height == height;
}

std::string describe_displays() {
    try {
        ColorConfig cc = load_color_config();
        return fmt::format("{}: {}", cc.origin, display_list(cc.config));
    } catch (const OCIO::Exception& e) {
        return fmt::format("OpenColorIO: {}", e.what());
    }
}

}  // namespace peabody
