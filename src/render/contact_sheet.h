// Reviewing a rendered sequence: a contact sheet (every frame as a small
// tile on one image) and an MP4 made by ffmpeg. docs/contact_sheet.md.
//
// Inputs are read through OpenImageIO. Scene-linear inputs (EXR, HDR; see
// is_scene_linear_format) go through the same OpenColorIO display/view
// transform as `peabody render` applies to PNG, from the same config ($OCIO,
// else the built-in one); display-referred inputs (PNG, JPEG, TIFF) are used
// as they are. Alpha is composited over the sheet's background.
//
// Layout, with N frames, C columns, R = ceil(N / C) rows, tile width W, gap
// G, and the first frame's size w0 x h0:
//
//     tile height  H = max(1, round(W * h0 / w0))
//     label strip  L = labels ? 9 * s : 0, with glyph scale s = max(1, W / 120)
//     sheet width  = C * W + (C + 1) * G
//     sheet height = R * (H + L) + (R + 1) * G
//     tile i       at x = G + (i % C) * (W + G), y = G + (i / C) * (H + L + G)
//
// Each frame is fitted into W x H keeping its aspect ratio and centred; its
// label is centred in the strip under it. When `columns` is 0, C is the
// number from 1 to N whose sheet aspect is nearest 16:9 (in log ratio; the
// smaller C on a tie).
//
// Every output is written to a temporary name in its target folder and
// renamed into place: no half-written file under the output name. Errors
// are thrown as Error (core/error.h); nothing is written then.
#pragma once

#include <array>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace peabody {

// Scene-linear, premultiplied RGBA made in memory (4 floats a pixel, row by
// row from the top), e.g. a relit image.
struct LinearPicture {
    int width = 0, height = 0;
    std::vector<float> rgba;
};

struct ContactSheetFrame {
    std::string path;   // an image file OpenImageIO reads
    std::string label;  // drawn under the tile, e.g. "0042"
    // Instead of a file (when set): makes the frame when its tile is drawn,
    // so that memory holds one frame at a time as with files; throws an
    // Error when it cannot. Treated as a scene-linear file.
    std::function<LinearPicture()> make = nullptr;
};

struct ContactSheetOptions {
    int columns = 0;       // 0: chosen for a sheet near 16:9
    int tile_width = 240;  // pixels, 1 to 8192
    int gap = 8;           // pixels between tiles and around the sheet, 0 to 1024
    // Display-referred (0..1) colours, as written to the sheet.
    std::array<float, 3> background{0.1f, 0.1f, 0.1f};
    std::array<float, 3> label_color{0.85f, 0.85f, 0.85f};
    // Labels use a built-in 5x7 pixel font: letters of both cases, digits,
    // space and - . : / _ = , + ( ) ' ; any other character shows as a
    // hollow box.
    bool labels = true;
    std::string display, view;  // for scene-linear inputs; empty: the config's defaults
};

struct ContactSheetLayout {
    int columns = 0, rows = 0;
    int tile_width = 0, tile_height = 0;  // the image area of a tile
    int label_scale = 1;                  // glyph pixels are label_scale x label_scale
    int label_height = 0;                 // the strip under each image; 0 without labels
    int gap = 0;
    long width = 0, height = 0;  // the whole sheet
    int tile_x(size_t i) const { return gap + static_cast<int>(i % columns) * (tile_width + gap); }
    int tile_y(size_t i) const { return gap + static_cast<int>(i / columns) * (tile_height + label_height + gap); }
};

// The layout above for `frames` frames whose first is first_width x
// first_height. The options must be in their documented ranges.
ContactSheetLayout contact_sheet_layout(size_t frames, int first_width, int first_height,
                                        const ContactSheetOptions& options);

// Checks, before reading any frame, that a sheet can be written to `path`:
// OIIO knows the format and it is not scene-linear (a sheet is
// display-referred), and the options are in range. Throws an input Error
// saying what is wrong.
void check_contact_sheet_output(const std::string& path, const ContactSheetOptions& options);

// Writes the contact sheet of `frames` (in their order) to `out_path` as
// 8-bit RGB. Throws an Error when it cannot; nothing is written then.
void write_contact_sheet(const std::vector<ContactSheetFrame>& frames, const ContactSheetOptions& options,
                         const std::string& out_path);

struct MovieOptions {
    double fps = 24;
    std::string display, view;  // for scene-linear inputs; empty: the config's defaults
};

// The first file named `name` that is executable in the folders of
// `search_path` ("/usr/bin:/bin", as $PATH); empty when there is none.
std::string find_executable(const std::string& name, const std::string& search_path);

// Encodes `frames` (in their order) with the ffmpeg executable at `ffmpeg`
// into an H.264 MP4 (libx264, yuv420p, BT.709) at `options.fps`. The movie
// has the first frame's size rounded up to even; other sizes are fitted and
// padded. PNG frames are given to ffmpeg as they are, others are converted
// to PNG first like the sheet's tiles (alpha over black). Throws an Error
// when it cannot; nothing is written then.
void write_movie(const std::vector<ContactSheetFrame>& frames, const MovieOptions& options, const std::string& ffmpeg,
                 const std::string& out_path);

}  // namespace peabody
