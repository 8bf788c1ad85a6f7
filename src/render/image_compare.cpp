#include "render/image_compare.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include "core/error.h"
#include "render/atomic_file.h"
#include "render/image_file.h"

namespace fs = std::filesystem;

namespace peabody {

namespace {

void read_float(OIIO::ImageBuf& image, const std::string& path) {
    image.reset(path);
    if (!image.read(0, 0, true, OIIO::TypeDesc::FLOAT))
        throw Error(fmt::format("cannot read '{}': {}", path, image.geterror()));
}

double brightest(const OIIO::ImageBuf& image) {
    const OIIO::ImageBufAlgo::PixelStats stats = OIIO::ImageBufAlgo::computePixelStats(image);
    double m = 0;
    for (float v : stats.max)
        if (std::isfinite(v)) m = std::max(m, static_cast<double>(v));
    return m;
}

// Writes `image` in `type` as `format`, whole or not at all (image_file.h):
// a reader never sees half a picture.
void write_atomically(const OIIO::ImageBuf& image, const std::string& target, OIIO::TypeDesc type, const char* format) {
    create_parent_folder(target);
    auto out = OIIO::ImageOutput::create(format);
    if (!out) throw Error(fmt::format("cannot write '{}': {}", target, OIIO::geterror()));
    OIIO::ImageSpec spec = image.spec();
    spec.set_format(type);
    std::vector<unsigned char> encoded;
    write_image_file(
        std::move(out), target, spec, [&](OIIO::ImageOutput& o) { return image.write(&o); }, encoded);
}

}  // namespace

ImageComparison compare_images(const std::string& reference, const std::string& rendered,
                               const CompareThresholds& thresholds) {
    OIIO::ImageBuf ref, got;
    read_float(ref, reference);
    read_float(got, rendered);
    const OIIO::ImageSpec &rs = ref.spec(), &gs = got.spec();
    if (rs.width != gs.width || rs.height != gs.height)
        throw Error(fmt::format("the render is {}x{}, the reference {}x{}", gs.width, gs.height, rs.width, rs.height));
    if (rs.channelnames != gs.channelnames)
        throw Error(fmt::format("the render has channels {}, the reference {}", fmt::join(gs.channelnames, ","),
                                fmt::join(rs.channelnames, ",")));
    const OIIO::ImageBufAlgo::CompareResults cmp =
        OIIO::ImageBufAlgo::compare(got, ref, static_cast<float>(thresholds.value), static_cast<float>(thresholds.value));
    // OIIO sets cmp.error when any value is past the threshold ("not equal"),
    // so real failures are read from the buffers.
    if (got.has_error() || ref.has_error())
        throw Error(fmt::format("cannot compare: {}{}", got.geterror(), ref.geterror()));
    ImageComparison result;
    result.pixels = static_cast<long long>(rs.width) * rs.height;
    result.failing = static_cast<long long>(cmp.nfail);
    result.allowed = static_cast<long long>(std::floor(thresholds.failing_fraction * static_cast<double>(result.pixels)));
    result.max_error = cmp.maxerror;
    result.max_x = cmp.maxx;
    result.max_y = cmp.maxy;
    result.max_channel = cmp.maxc >= 0 && cmp.maxc < rs.nchannels ? std::string(rs.channel_name(cmp.maxc)) : std::string();
    result.brightest_reference = brightest(ref);
    // A NaN anywhere is a failure, never a pass by comparison with NaN.
    result.pass = std::isfinite(result.max_error) && result.failing <= result.allowed &&
                  result.max_error <= thresholds.max_error;
    return result;
}

double brightest_value(const std::string& path) {
    OIIO::ImageBuf image;
    read_float(image, path);
    return brightest(image);
}

void write_difference_images(const std::string& reference, const std::string& rendered,
                             const CompareThresholds& thresholds, const std::string& diff_exr,
                             const std::string& diff_png) {
    OIIO::ImageBuf ref, got;
    read_float(ref, reference);
    read_float(got, rendered);
    const OIIO::ImageBuf diff = OIIO::ImageBufAlgo::absdiff(got, ref);
    if (diff.has_error()) throw Error(fmt::format("cannot subtract the images: {}", diff.geterror()));
    write_atomically(diff, diff_exr, OIIO::TypeDesc::FLOAT, "openexr");

    const OIIO::ImageSpec& ds = diff.spec();
    const int r = std::max(0, ref.spec().channelindex("R")), g = ref.spec().channelindex("G"),
              b = ref.spec().channelindex("B");
    OIIO::ImageBuf map(OIIO::ImageSpec(ds.width, ds.height, 3, OIIO::TypeDesc::FLOAT));
    std::vector<float> d(static_cast<size_t>(ds.nchannels)), v(static_cast<size_t>(ref.spec().nchannels));
    auto worst_at = [&](int x, int y) {
        diff.getpixel(x, y, d.data(), ds.nchannels);
        float worst = 0;
        for (float e : d) worst = std::isnan(e) ? INFINITY : std::max(worst, e);
        return worst;
    };
    double cap = std::max(thresholds.max_error, thresholds.value);
    if (cap <= thresholds.value) {
        // No cap above the value threshold (the exact rule: both are 0):
        // the red runs up to the largest difference there is, so that a
        // small change still looks smaller than a large one.
        for (int y = 0; y < ds.height; ++y)
            for (int x = 0; x < ds.width; ++x) {
                const float worst = worst_at(x, y);
                if (std::isfinite(worst)) cap = std::max(cap, static_cast<double>(worst));
            }
    }
    for (int y = 0; y < ds.height; ++y)
        for (int x = 0; x < ds.width; ++x) {
            const float worst = worst_at(x, y);
            float rgb[3];
            if (worst > thresholds.value) {
                const double k = cap > thresholds.value ? std::min(1.0, (worst - thresholds.value) / (cap - thresholds.value)) : 1.0;
                rgb[0] = static_cast<float>(0.35 + 0.65 * k);
                rgb[1] = rgb[2] = 0.0f;
            } else {
                // The reference's luminance, dimmed and roughly gamma-encoded,
                // so a person can see where on the picture the red is.
                ref.getpixel(x, y, v.data(), static_cast<int>(v.size()));
                const double lum = 0.2126 * v[r] + 0.7152 * (g >= 0 ? v[g] : v[r]) + 0.0722 * (b >= 0 ? v[b] : v[r]);
                const float grey = static_cast<float>(0.35 * std::pow(std::clamp(lum, 0.0, 1.0), 1 / 2.2));
                rgb[0] = rgb[1] = rgb[2] = grey;
            }
            map.setpixel(x, y, rgb, 3);
        }
    write_atomically(map, diff_png, OIIO::TypeDesc::UINT8, "png");
}

}  // namespace peabody
