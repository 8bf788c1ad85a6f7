#include "render/contact_sheet.h"

#include <OpenColorIO/OpenColorIO.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "core/error.h"
#include "render/atomic_file.h"
#include "render/color_management.h"
#include "render/image_file.h"
#include "render/image_output.h"

namespace fs = std::filesystem;

namespace peabody {

namespace {

// A sheet is held as float RGB (12 bytes a pixel) before it is quantised:
// 2^26 pixels is 800 MB, far past any sequence's sheet, yet a typo in
// --tile-width cannot exhaust memory.
constexpr long kMaxSheetPixels = 1L << 26;
constexpr long kMaxSheetSide = 65535;  // JPEG's limit, and more than any screen

std::string lower_extension(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext;
}

// ---- Colour -------------------------------------------------------------

bool is_scene_linear(const ContactSheetFrame& f) { return f.make || is_scene_linear_format(f.path); }

bool any_scene_linear(const std::vector<ContactSheetFrame>& frames) {
    return std::any_of(frames.begin(), frames.end(), is_scene_linear);
}

// An image ready to composite: display-referred RGBA in 0..1, alpha
// associated (premultiplied), since filtering and "over" both want that.
struct Picture {
    int width = 0, height = 0;
    std::vector<float> rgba;
};

// Reads `path` into RGBA as the file holds it: scene-linear and associated
// for EXR and HDR, display-referred and associated for the rest.
Picture read_file_rgba(const std::string& path) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) throw Error(fmt::format("cannot read '{}': {}", path, OIIO::geterror()));
    const OIIO::ImageSpec spec = in->spec();
    // Colour by channel name (an EXR of peabody's has AOVs after RGBA), else
    // the first three channels; a grey image repeats its first.
    auto index = [&](const char* name, int fallback) {
        const int i = spec.channelindex(name);
        return i >= 0 ? i : fallback;
    };
    const bool grey = spec.nchannels < 3;
    const int r = grey ? 0 : index("R", 0), g = grey ? 0 : index("G", 1), b = grey ? 0 : index("B", 2);
    const int a = spec.alpha_channel;
    // Only the channels up to the last one used, not a 30-channel AOV file.
    const int nch = std::max({r, g, b, a}) + 1;
    const size_t n = static_cast<size_t>(spec.width) * spec.height;
    std::vector<float> px(n * nch);
    if (!in->read_image(0, 0, 0, nch, OIIO::TypeDesc::FLOAT, px.data()))
        throw Error(fmt::format("cannot read '{}': {}", path, in->geterror()));
    Picture pic;
    pic.width = spec.width;
    pic.height = spec.height;
    pic.rgba.resize(n * 4);
    for (size_t p = 0; p < n; ++p) {
        const float* s = &px[p * nch];
        float* d = &pic.rgba[p * 4];
        d[0] = s[r];
        d[1] = s[g];
        d[2] = s[b];
        d[3] = a >= 0 ? s[a] : 1.0f;
    }
    return pic;
}

// Reads or makes `frame` into display-referred RGBA. `proc` is needed only
// for scene-linear frames.
Picture read_picture(const ContactSheetFrame& frame, const OCIO::ConstCPUProcessorRcPtr& proc) {
    Picture pic;
    if (frame.make) {
        LinearPicture made = frame.make();
        if (made.width < 1 || made.height < 1 || made.rgba.size() != static_cast<size_t>(made.width) * made.height * 4)
            throw Error(fmt::format("the image of tile '{}' has no pixels", frame.label));
        pic.width = made.width;
        pic.height = made.height;
        pic.rgba = std::move(made.rgba);
    } else {
        pic = read_file_rgba(frame.path);
    }
    const bool linear = is_scene_linear(frame);
    const size_t n = static_cast<size_t>(pic.width) * pic.height;
    // OIIO hands PNG and TIFF colour over already associated. EXR colour is
    // associated too, but the display transform is not linear: as in
    // image_output.cpp, it applies to un-premultiplied colour.
    if (linear) {
        for (size_t p = 0; p < n; ++p) {
            float* d = &pic.rgba[p * 4];
            const float k = d[3] > 0 ? 1.0f / d[3] : 1.0f;
            for (int c = 0; c < 3; ++c) d[c] *= k;
        }
        try {
            OCIO::PackedImageDesc desc(pic.rgba.data(), pic.width, pic.height, 4);  // alpha is left alone
            proc->apply(desc);
        } catch (const OCIO::Exception& e) {
            throw Error(fmt::format("OpenColorIO: {}", e.what()));
        }
    }
    for (size_t p = 0; p < n; ++p) {
        float* d = &pic.rgba[p * 4];
        d[3] = std::clamp(d[3], 0.0f, 1.0f);
        for (int c = 0; c < 3; ++c) d[c] = std::clamp(d[c], 0.0f, 1.0f) * (linear ? d[3] : 1.0f);
    }
    return pic;
}

// `pic` resized to exactly w x h (OIIO's default filters: lanczos3 down,
// blackman-harris up); a picture already that size is left untouched, so
// its pixels reach the sheet exactly.
void resize_picture(Picture& pic, int w, int h) {
    if (pic.width == w && pic.height == h) return;
    OIIO::ImageBuf src(OIIO::ImageSpec(pic.width, pic.height, 4, OIIO::TypeDesc::FLOAT));
    src.set_pixels(src.roi(), OIIO::TypeDesc::FLOAT, pic.rgba.data());
    OIIO::ImageBuf dst = OIIO::ImageBufAlgo::resize(src, "", 0.0f, OIIO::ROI(0, w, 0, h, 0, 1, 0, 4));
    if (dst.has_error()) throw Error(fmt::format("cannot resize an image: {}", dst.geterror()));
    pic.width = w;
    pic.height = h;
    pic.rgba.assign(static_cast<size_t>(w) * h * 4, 0.0f);
    dst.get_pixels(dst.roi(), OIIO::TypeDesc::FLOAT, pic.rgba.data());
}

// ---- Labels -------------------------------------------------------------

// OIIO's render_text needs a font file: its default (DroidSans) is not in
// Debian's package, so on Debian 12 it fails with "Could not set default
// font face" unless a font is named and installed (fonts-dejavu). A farm
// node may have neither, and labels should look the same on every machine,
// so they are drawn with this 5x7 font instead. Rows top to bottom, bit 4
// the leftmost pixel.
struct Glyph {
    char c;
    uint8_t rows[7];
};
constexpr Glyph kFont[] = {
    {'0', {0b01110, 0b10001, 0b10011, 0b10101, 0b11001, 0b10001, 0b01110}},
    {'1', {0b00100, 0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110}},
    {'2', {0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0b01000, 0b11111}},
    {'3', {0b11111, 0b00010, 0b00100, 0b00010, 0b00001, 0b10001, 0b01110}},
    {'4', {0b00010, 0b00110, 0b01010, 0b10010, 0b11111, 0b00010, 0b00010}},
    {'5', {0b11111, 0b10000, 0b11110, 0b00001, 0b00001, 0b10001, 0b01110}},
    {'6', {0b00110, 0b01000, 0b10000, 0b11110, 0b10001, 0b10001, 0b01110}},
    {'7', {0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b01000, 0b01000}},
    {'8', {0b01110, 0b10001, 0b10001, 0b01110, 0b10001, 0b10001, 0b01110}},
    {'9', {0b01110, 0b10001, 0b10001, 0b01111, 0b00001, 0b00010, 0b01100}},
    {' ', {0, 0, 0, 0, 0, 0, 0}},
    {'-', {0, 0, 0, 0b11111, 0, 0, 0}},
    {'.', {0, 0, 0, 0, 0, 0b01100, 0b01100}},
    {':', {0, 0b01100, 0b01100, 0, 0b01100, 0b01100, 0}},
    {'/', {0b00001, 0b00010, 0b00010, 0b00100, 0b01000, 0b01000, 0b10000}},
    {'_', {0, 0, 0, 0, 0, 0, 0b11111}},
    // Letters and the punctuation of light names and lighting variants (the
    // HD44780 character ROM's shapes, lower case included).
    {'A', {0b01110, 0b10001, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001}},
    {'B', {0b11110, 0b10001, 0b10001, 0b11110, 0b10001, 0b10001, 0b11110}},
    {'C', {0b01110, 0b10001, 0b10000, 0b10000, 0b10000, 0b10001, 0b01110}},
    {'D', {0b11100, 0b10010, 0b10001, 0b10001, 0b10001, 0b10010, 0b11100}},
    {'E', {0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b11111}},
    {'F', {0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b10000}},
    {'G', {0b01110, 0b10001, 0b10000, 0b10111, 0b10001, 0b10001, 0b01111}},
    {'H', {0b10001, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001}},
    {'I', {0b01110, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110}},
    {'J', {0b00111, 0b00010, 0b00010, 0b00010, 0b00010, 0b10010, 0b01100}},
    {'K', {0b10001, 0b10010, 0b10100, 0b11000, 0b10100, 0b10010, 0b10001}},
    {'L', {0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b11111}},
    {'M', {0b10001, 0b11011, 0b10101, 0b10101, 0b10001, 0b10001, 0b10001}},
    {'N', {0b10001, 0b10001, 0b11001, 0b10101, 0b10011, 0b10001, 0b10001}},
    {'O', {0b01110, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110}},
    {'P', {0b11110, 0b10001, 0b10001, 0b11110, 0b10000, 0b10000, 0b10000}},
    {'Q', {0b01110, 0b10001, 0b10001, 0b10001, 0b10101, 0b10010, 0b01101}},
    {'R', {0b11110, 0b10001, 0b10001, 0b11110, 0b10100, 0b10010, 0b10001}},
    {'S', {0b01111, 0b10000, 0b10000, 0b01110, 0b00001, 0b00001, 0b11110}},
    {'T', {0b11111, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100}},
    {'U', {0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110}},
    {'V', {0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01010, 0b00100}},
    {'W', {0b10001, 0b10001, 0b10001, 0b10101, 0b10101, 0b10101, 0b01010}},
    {'X', {0b10001, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001, 0b10001}},
    {'Y', {0b10001, 0b10001, 0b10001, 0b01010, 0b00100, 0b00100, 0b00100}},
    {'Z', {0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0b11111}},
    {'a', {0, 0, 0b01110, 0b00001, 0b01111, 0b10001, 0b01111}},
    {'b', {0b10000, 0b10000, 0b10110, 0b11001, 0b10001, 0b10001, 0b11110}},
    {'c', {0, 0, 0b01110, 0b10000, 0b10000, 0b10001, 0b01110}},
    {'d', {0b00001, 0b00001, 0b01101, 0b10011, 0b10001, 0b10001, 0b01111}},
    {'e', {0, 0, 0b01110, 0b10001, 0b11111, 0b10000, 0b01110}},
    {'f', {0b00110, 0b01001, 0b01000, 0b11100, 0b01000, 0b01000, 0b01000}},
    {'g', {0, 0b01111, 0b10001, 0b10001, 0b01111, 0b00001, 0b01110}},
    {'h', {0b10000, 0b10000, 0b10110, 0b11001, 0b10001, 0b10001, 0b10001}},
    {'i', {0b00100, 0, 0b01100, 0b00100, 0b00100, 0b00100, 0b01110}},
    {'j', {0b00010, 0, 0b00110, 0b00010, 0b00010, 0b10010, 0b01100}},
    {'k', {0b10000, 0b10000, 0b10010, 0b10100, 0b11000, 0b10100, 0b10010}},
    {'l', {0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110}},
    {'m', {0, 0, 0b11010, 0b10101, 0b10101, 0b10001, 0b10001}},
    {'n', {0, 0, 0b10110, 0b11001, 0b10001, 0b10001, 0b10001}},
    {'o', {0, 0, 0b01110, 0b10001, 0b10001, 0b10001, 0b01110}},
    {'p', {0, 0, 0b11110, 0b10001, 0b11110, 0b10000, 0b10000}},
    {'q', {0, 0, 0b01101, 0b10011, 0b01111, 0b00001, 0b00001}},
    {'r', {0, 0, 0b10110, 0b11001, 0b10000, 0b10000, 0b10000}},
    {'s', {0, 0, 0b01110, 0b10000, 0b01110, 0b00001, 0b11110}},
    {'t', {0b01000, 0b01000, 0b11100, 0b01000, 0b01000, 0b01001, 0b00110}},
    {'u', {0, 0, 0b10001, 0b10001, 0b10001, 0b10011, 0b01101}},
    {'v', {0, 0, 0b10001, 0b10001, 0b10001, 0b01010, 0b00100}},
    {'w', {0, 0, 0b10001, 0b10001, 0b10101, 0b10101, 0b01010}},
    {'x', {0, 0, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001}},
    {'y', {0, 0, 0b10001, 0b10001, 0b01111, 0b00001, 0b01110}},
    {'z', {0, 0, 0b11111, 0b00010, 0b00100, 0b01000, 0b11111}},
    {'=', {0, 0, 0b11111, 0, 0b11111, 0, 0}},
    {',', {0, 0, 0, 0, 0b01100, 0b00100, 0b01000}},
    {'+', {0, 0b00100, 0b00100, 0b11111, 0b00100, 0b00100, 0}},
    {'(', {0b00010, 0b00100, 0b01000, 0b01000, 0b01000, 0b00100, 0b00010}},
    {')', {0b01000, 0b00100, 0b00010, 0b00010, 0b00010, 0b00100, 0b01000}},
    {'\'', {0b01100, 0b00100, 0b01000, 0, 0, 0, 0}},
};
constexpr Glyph kUnknownGlyph = {'?', {0b11111, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b11111}};

const Glyph& glyph(char c) {
    for (const Glyph& g : kFont)
        if (g.c == c) return g;
    return kUnknownGlyph;
}

struct Sheet {
    long width = 0, height = 0;
    std::vector<float> rgb;
    float* at(long x, long y) { return &rgb[static_cast<size_t>(y * width + x) * 3]; }
};

// Draws `text` centred in [x0, x0 + w) with its top at y, clipped to that
// span: 6 * s pixels a character (5 of glyph, 1 of space).
void draw_label(Sheet& sheet, const std::string& text, int x0, int y, int w, int s, const std::array<float, 3>& color) {
    const int text_width = static_cast<int>(text.size()) * 6 * s - s;
    const int left = x0 + std::max(0, (w - text_width) / 2);
    for (size_t k = 0; k < text.size(); ++k) {
        const Glyph& g = glyph(text[k]);
        for (int row = 0; row < 7; ++row)
            for (int col = 0; col < 5; ++col) {
                if (!(g.rows[row] & (0x10 >> col))) continue;
                const int px = left + static_cast<int>(k) * 6 * s + col * s;
                if (px + s > x0 + w) continue;
                for (int dy = 0; dy < s; ++dy)
                    for (int dx = 0; dx < s; ++dx)
                        std::copy(color.begin(), color.end(), sheet.at(px + dx, y + row * s + dy));
            }
    }
}

// ---- Files --------------------------------------------------------------

// Writes float pixels in 0..1 as 8 bits (OIIO rounds to nearest), whole or
// not at all (image_file.h).
void write_8bit(const fs::path& target, long width, long height, int nch, const std::vector<float>& pixels) {
    create_parent_folder(target);
    auto out = OIIO::ImageOutput::create(target.string());  // the format comes from the target's extension
    if (!out) throw Error(fmt::format("cannot write '{}': {}", target.string(), OIIO::geterror()));
    const OIIO::ImageSpec spec(static_cast<int>(width), static_cast<int>(height), nch, OIIO::TypeDesc::UINT8);
    std::vector<unsigned char> encoded;
    write_image_file(
        std::move(out), target, spec,
        [&](OIIO::ImageOutput& o) { return o.write_image(OIIO::TypeDesc::FLOAT, pixels.data()); }, encoded);
}

}  // namespace

// ---- Sheet --------------------------------------------------------------

ContactSheetLayout contact_sheet_layout(size_t frames, int first_width, int first_height,
                                        const ContactSheetOptions& options) {
    ContactSheetLayout l;
    l.tile_width = options.tile_width;
    // Bounded so that a 1-pixel-wide frame cannot overflow an int; such a
    // sheet is refused for its size anyway.
    const double tile_height =
        std::round(static_cast<double>(options.tile_width) * first_height / std::max(first_width, 1));
    l.tile_height = static_cast<int>(std::clamp(tile_height, 1.0, 1e6));
    l.label_scale = std::max(1, options.tile_width / 120);
    l.label_height = options.labels ? 9 * l.label_scale : 0;
    l.gap = options.gap;
    const long n = static_cast<long>(std::max<size_t>(frames, 1));
    auto size_for = [&](long columns, long& width, long& height) {
        const long rows = (n + columns - 1) / columns;
        width = columns * l.tile_width + (columns + 1) * l.gap;
        height = rows * (l.tile_height + l.label_height) + (rows + 1) * l.gap;
    };
    long columns = options.columns;
    if (columns <= 0) {
        // Nearest 16:9 in log ratio: twice too wide (32:9) and twice too
        // tall (8:9) are equally far.
        double best = INFINITY;
        for (long c = 1; c <= n; ++c) {
            long w, h;
            size_for(c, w, h);
            const double distance = std::abs(std::log(static_cast<double>(w) / h / (16.0 / 9.0)));
            if (distance < best) {
                best = distance;
                columns = c;
            }
        }
    }
    l.columns = static_cast<int>(columns);
    l.rows = static_cast<int>((n + columns - 1) / columns);
    size_for(columns, l.width, l.height);
    return l;
}

void check_contact_sheet_output(const std::string& path, const ContactSheetOptions& options) {
    if (options.tile_width < 1 || options.tile_width > 8192)
        throw input_error(fmt::format("the tile width must be 1 to 8192 pixels, not {}", options.tile_width));
    if (options.gap < 0 || options.gap > 1024)
        throw input_error(fmt::format("the gap must be 0 to 1024 pixels, not {}", options.gap));
    if (options.columns < 0)
        throw input_error(fmt::format("the number of columns must be positive, not {}", options.columns));
    if (is_scene_linear_format(path))
        throw input_error(
            fmt::format("'{}': a contact sheet is display-referred; write it as .png, .jpg or .tif", path));
    // The format, and the display and view named for scene-linear inputs,
    // are checked exactly as `peabody render` checks a PNG output.
    ImageOptions image_options;
    image_options.display = options.display;
    image_options.view = options.view;
    check_image_output(path, image_options);
}

void write_contact_sheet(const std::vector<ContactSheetFrame>& frames, const ContactSheetOptions& options,
                         const std::string& out_path) {
    check_contact_sheet_output(out_path, options);
    if (frames.empty()) throw Error("a contact sheet needs at least one frame");
    OCIO::ConstCPUProcessorRcPtr proc;
    if (any_scene_linear(frames)) proc = display_processor(options.display, options.view);

    // Frames are read one at a time, so memory is the sheet plus one frame.
    // The first fixes the tile height, hence the sheet's size.
    Sheet sheet;
    ContactSheetLayout layout;
    for (size_t i = 0; i < frames.size(); ++i) {
        Picture pic = read_picture(frames[i], proc);
        if (i == 0) {
            layout = contact_sheet_layout(frames.size(), pic.width, pic.height, options);
            if (layout.width > kMaxSheetSide || layout.height > kMaxSheetSide ||
                layout.width * layout.height > kMaxSheetPixels)
                throw Error(
                    fmt::format("the contact sheet would be {}x{} pixels, more than {} pixels or {} on a side; "
                                "use a smaller tile width",
                                layout.width, layout.height, kMaxSheetPixels, kMaxSheetSide));
            sheet.width = layout.width;
            sheet.height = layout.height;
            sheet.rgb.resize(static_cast<size_t>(sheet.width * sheet.height) * 3);
            for (size_t p = 0; p < sheet.rgb.size(); p += 3)
                std::copy(options.background.begin(), options.background.end(), &sheet.rgb[p]);
        }
        // Fit: the largest size of the same aspect within the tile, centred.
        const double scale = std::min(static_cast<double>(layout.tile_width) / pic.width,
                                      static_cast<double>(layout.tile_height) / pic.height);
        const int w = std::clamp(static_cast<int>(std::lround(pic.width * scale)), 1, layout.tile_width);
        const int h = std::clamp(static_cast<int>(std::lround(pic.height * scale)), 1, layout.tile_height);
        resize_picture(pic, w, h);
        const int x0 = layout.tile_x(i) + (layout.tile_width - w) / 2;
        const int y0 = layout.tile_y(i) + (layout.tile_height - h) / 2;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const float* f = &pic.rgba[(static_cast<size_t>(y) * w + x) * 4];
                float* s = sheet.at(x0 + x, y0 + y);
                for (int c = 0; c < 3; ++c) s[c] = std::clamp(f[c] + s[c] * (1.0f - f[3]), 0.0f, 1.0f);  // over
            }
        if (options.labels)
            draw_label(sheet, frames[i].label, layout.tile_x(i),
                       layout.tile_y(i) + layout.tile_height + layout.label_scale, layout.tile_width,
                       layout.label_scale, options.label_color);
    }
    write_8bit(out_path, sheet.width, sheet.height, 3, sheet.rgb);
}

// ---- Movie --------------------------------------------------------------

std::string find_executable(const std::string& name, const std::string& search_path) {
    std::stringstream folders(search_path);
    std::string folder;
    while (std::getline(folders, folder, ':')) {
        if (folder.empty()) continue;  // an empty entry means ".", which a tool should not pick up by accident
        const fs::path candidate = fs::path(folder) / name;
        std::error_code ec;
        if (fs::is_regular_file(candidate, ec) && access(candidate.c_str(), X_OK) == 0) return candidate.string();
    }
    return {};
}

namespace {

// A fresh folder under $TMPDIR (or /tmp), removed with what it holds.
struct TempFolder {
    fs::path path;
    TempFolder() {
        std::string templ = (fs::temp_directory_path() / "peabody-movie-XXXXXX").string();
        if (mkdtemp(templ.data())) path = templ;
    }
    ~TempFolder() {
        std::error_code ignored;
        if (!path.empty()) fs::remove_all(path, ignored);
    }
};

// Runs `args` (args[0] is the program's path) without a shell, so no file
// name is ever interpreted, and waits for it. Throws an Error when it
// cannot run or does not succeed.
void run_program(const std::vector<std::string>& args) {
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    pid_t pid = 0;
    if (int rc = posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ); rc != 0)
        throw Error(fmt::format("cannot run '{}': {}", args[0], std::strerror(rc)));
    int status = 0;
    while (waitpid(pid, &status, 0) < 0)
        if (errno != EINTR) throw Error(fmt::format("cannot wait for '{}': {}", args[0], std::strerror(errno)));
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return;
    if (WIFSIGNALED(status)) throw Error(fmt::format("'{}' was killed by signal {}", args[0], WTERMSIG(status)));
    throw Error(fmt::format("'{}' failed with exit status {}; its messages are above", args[0], WEXITSTATUS(status)));
}

}  // namespace

void write_movie(const std::vector<ContactSheetFrame>& frames, const MovieOptions& options, const std::string& ffmpeg,
                 const std::string& out_path) {
    if (frames.empty()) throw Error("a movie needs at least one frame");
    if (!(options.fps > 0 && options.fps <= 1000))
        throw Error(fmt::format("the frame rate must be above 0 and at most 1000, not {}", options.fps));
    OCIO::ConstCPUProcessorRcPtr proc;
    if (any_scene_linear(frames)) proc = display_processor(options.display, options.view);
    TempFolder folder;
    if (folder.path.empty()) throw Error(fmt::format("cannot create a temporary folder: {}", std::strerror(errno)));

    // ffmpeg's image2 input wants one numbered sequence in one format, while
    // the frames may be any list (1-120:10) of any format: give it
    // 000000.png, 000001.png, ... as links to PNG frames and as PNGs
    // converted from the others.
    int width = 0, height = 0;
    for (size_t i = 0; i < frames.size(); ++i) {
        const fs::path name = folder.path / fmt::format("{:06}.png", i);
        if (lower_extension(frames[i].path) == ".png") {
            std::error_code ec;
            fs::create_symlink(fs::absolute(frames[i].path), name, ec);
            if (ec)
                throw Error(
                    fmt::format("cannot link '{}' in '{}': {}", frames[i].path, folder.path.string(), ec.message()));
            if (i == 0) {
                auto in = OIIO::ImageInput::open(frames[i].path);
                if (!in) throw Error(fmt::format("cannot read '{}': {}", frames[i].path, OIIO::geterror()));
                width = in->spec().width;
                height = in->spec().height;
            }
            continue;
        }
        const Picture pic = read_picture(frames[i], proc);
        if (i == 0) {
            width = pic.width;
            height = pic.height;
        }
        // Video has no alpha: associated colour is the frame over black.
        std::vector<float> rgb(static_cast<size_t>(pic.width) * pic.height * 3);
        for (size_t p = 0; p < rgb.size() / 3; ++p) std::copy_n(&pic.rgba[p * 4], 3, &rgb[p * 3]);
        write_8bit(name, pic.width, pic.height, 3, rgb);
    }

    // yuv420p halves the chroma resolution, so libx264 needs even sides:
    // every frame is fitted into the first one's size, then padded by at
    // most a pixel. The RGB -> YUV matrix is named (swscale's default is
    // BT.601) and the file tagged BT.709 with the sRGB curve, so players
    // show the colours of the PNGs.
    const int even_width = (width + 1) / 2 * 2, even_height = (height + 1) / 2 * 2;
    const std::string filter = fmt::format(
        "scale={0}:{1}:force_original_aspect_ratio=decrease,pad={2}:{3}:(ow-iw)/2:(oh-ih)/2,"
        "scale=out_color_matrix=bt709:out_range=tv,format=yuv420p",
        width, height, even_width, even_height);
    const fs::path target(out_path);
    create_parent_folder(target);
    const fs::path temp = temporary_path(target);
    // One option and its value a line.
    // clang-format off
    const std::vector<std::string> args{
        ffmpeg, "-nostdin", "-loglevel", "error", "-y",
        "-framerate", fmt::format("{}", options.fps),
        "-i", (folder.path / "%06d.png").string(),
        "-vf", filter,
        "-c:v", "libx264",
        "-pix_fmt", "yuv420p",
        "-colorspace", "bt709",
        "-color_primaries", "bt709",
        "-color_trc", "iec61966-2-1",
        "-color_range", "tv",
        "-f", "mp4", temp.string()};
    // clang-format on
    try {
        run_program(args);
        std::error_code ec;
        if (!(fs::is_regular_file(temp, ec) && fs::file_size(temp, ec) > 0))
            throw Error(fmt::format("'{}' wrote no movie", ffmpeg));
    } catch (const Error& e) {
        std::error_code ignored;
        fs::remove(temp, ignored);
        throw Error(fmt::format("cannot write '{}': {}", out_path, e.what()));
    }
    commit_temporary(temp, target);
}

}  // namespace peabody
