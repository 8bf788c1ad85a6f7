#include "relight_command.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "core/error.h"
#include "frame_files.h"
#include "motion/frame_list.h"
#include "render/contact_sheet.h"
#include "render/image_output.h"
#include "render/light_record.h"
#include "render/output_names.h"
#include "render/relight.h"

namespace peabody::cli {

namespace fs = std::filesystem;

namespace {

constexpr const char* kPrefix = "peabody relight";

void print_error(const Error& e) { report_error(kPrefix, e); }

// ---- Reading the lightings asked for --------------------------------------
//
// A mistake in the text of an option throws an Error pointing into it
// (Error::in_option), shown with a caret.

// Where one light setting was written, so that a problem found later (the
// light is not in the image, a channel cannot be scaled) points at it.
struct Source {
    std::string option, text;
    size_t offset = 0;
};

// A lighting asked for: the -o images (from --light and --ambient), or one
// tile of the study (a --variant).
struct Lighting {
    std::string label;
    Relighting relighting;
    std::vector<Source> sources;  // one per relighting.lights entry
    bool as_rendered = false;     // the stored beauty itself, not a sum of layers
};

// Numbers separated by commas in text[begin, end), each parsed whole.
std::vector<double> parse_numbers(const std::string& option, const std::string& text, size_t begin, size_t end) {
    std::vector<double> values;
    for (size_t pos = begin;;) {
        size_t stop = text.find(',', pos);
        if (stop == std::string::npos || stop > end) stop = end;
        if (pos == stop) throw Error::in_option(option, text, pos, "expected a number");
        double v = 0;
        const auto [ptr, ec] = std::from_chars(text.data() + pos, text.data() + stop, v);
        if (ec != std::errc() || ptr != text.data() + stop || !std::isfinite(v))
            throw Error::in_option(option, text, pos,
                                   fmt::format("expected a finite number, not '{}'", text.substr(pos, stop - pos)));
        values.push_back(v);
        if (stop == end) return values;
        pos = stop + 1;
    }
}

Imath::V3d parse_color(const std::string& option, const std::string& text, size_t begin, size_t end) {
    const std::vector<double> v = parse_numbers(option, text, begin, end);
    if (v.size() != 3)
        throw Error::in_option(option, text, begin,
                               fmt::format("expected a colour of three numbers R,G,B, not {} number{}", v.size(),
                                           v.size() == 1 ? "" : "s"));
    return Imath::V3d(v[0], v[1], v[2]);
}

// K (every channel) or R,G,B: what multiplies the lights' ambient colours.
Imath::V3d parse_ambient(const std::string& option, const std::string& text, size_t begin, size_t end) {
    const std::vector<double> v = parse_numbers(option, text, begin, end);
    if (v.size() == 1) return Imath::V3d(v[0], v[0], v[0]);
    if (v.size() == 3) return Imath::V3d(v[0], v[1], v[2]);
    throw Error::in_option(option, text, begin,
                           fmt::format("expected one number K or three R,G,B, not {} numbers", v.size()));
}

// NAME=R,G,B or NAME=off in text[begin, end).
void parse_light(const std::string& option, const std::string& text, size_t begin, size_t end, Lighting& into) {
    const size_t eq = text.find('=', begin);
    if (eq == std::string::npos || eq >= end)
        throw Error::in_option(option, text, begin, "expected NAME=R,G,B or NAME=off, e.g. key_bulb=1,0.8,0.6");
    if (eq == begin) throw Error::in_option(option, text, begin, "expected the name of a light before '='");
    LightSetting s;
    s.layer = text.substr(begin, eq - begin);
    if (eq + 1 == end) throw Error::in_option(option, text, eq + 1, "expected a colour R,G,B or 'off' after '='");
    if (text.compare(eq + 1, end - eq - 1, "off") == 0)
        s.off = true;
    else
        s.color = parse_color(option, text, eq + 1, end);
    into.relighting.lights.push_back(std::move(s));
    into.sources.push_back(Source{option, text, begin});
}

bool is_blank(char c) { return c == ' ' || c == '\t'; }

// "NAME: LIGHT=R,G,B LIGHT=off ambient=K ...": settings separated by blanks.
Lighting parse_variant(const std::string& text) {
    const std::string option = "--variant";
    const size_t colon = text.find(':');
    if (colon == std::string::npos)
        throw Error::in_option(
            option, text, 0,
            "expected 'NAME: SETTING ...', e.g. \"warm: key_bulb=1,0.8,0.6 fill_bulb=off ambient=0.5\"");
    size_t first = 0, last = colon;
    while (first < last && is_blank(text[first])) ++first;
    while (last > first && is_blank(text[last - 1])) --last;
    if (first == last) throw Error::in_option(option, text, colon, "expected the variant's name before ':'");
    Lighting v;
    v.label = text.substr(first, last - first);
    for (size_t pos = colon + 1; pos < text.size();) {
        if (is_blank(text[pos])) {
            ++pos;
            continue;
        }
        size_t end = pos;
        while (end < text.size() && !is_blank(text[end])) ++end;
        if (text.compare(pos, 8, "ambient=") == 0 && pos + 8 <= end) {
            if (pos + 8 == end) throw Error::in_option(option, text, end, "expected K or R,G,B after 'ambient='");
            v.relighting.ambient_scale = parse_ambient(option, text, pos + 8, end);
        } else {
            parse_light(option, text, pos, end, v);
        }
        pos = end;
    }
    return v;
}

// ---- Checking an image against the lightings ------------------------------

struct Prepared {
    LayeredImage image;
    std::vector<LightRecord> rendered;  // its peabody:lights
    LayerChannels channels;
};

// Reads `path` (its header only, or all of it) and finds what relighting
// needs. Throws an Error saying why it cannot be relit.
Prepared prepare(const std::string& path, bool header_only, const Limits& limits) {
    Prepared p;
    p.image = read_layered_image(path, header_only);
    // A header can ask for any size; it is checked before the pixels are read.
    const auto w = static_cast<uint64_t>(p.image.width), h = static_cast<uint64_t>(p.image.height);
    if (w > limits.resolution || h > limits.resolution || w * h > limits.pixels)
        throw Error(
            fmt::format("'{}' is {}x{} pixels, beyond the limits resolution ({}) and pixels ({}); raise them with "
                        "--limit if this is meant",
                        path, w, h, limits.resolution, limits.pixels));
    const std::string hint = "render it with the light layers (--aov all, or at least ambient,unlit,lights)";
    const std::string text = string_attribute(p.image, "peabody:lights");
    if (text.empty())
        throw Error(
            fmt::format("'{}' cannot be relit: it does not record the colours its lights were rendered with "
                        "(peabody:lights); {}",
                        path, hint));
    try {
        p.rendered = lights_from_text(text);
    } catch (const Error& e) {
        throw e.within(fmt::format("'{}' cannot be relit: its peabody:lights attribute does not read: ", path));
    }
    try {
        p.channels = find_layer_channels(p.image.channels, p.rendered);
    } catch (const Error& e) {
        throw Error(fmt::format("'{}' cannot be relit: {}; {}", path, e.what(), hint));
    }
    return p;
}

// The lights and layer scales of `lighting` for image `p`.
struct Plan {
    std::vector<LightRecord> relit;
    LayerScales scales;
};

// The plan of `lighting` for image `p`. Reports every problem, pointing into
// the option that caused it; nothing when there was one.
std::optional<Plan> plan(const Prepared& p, const std::string& path, const Lighting& lighting) {
    bool ok = true;
    for (size_t i = 0; i < lighting.sources.size(); ++i) {
        const Source& s = lighting.sources[i];
        try {
            check_light(p.rendered, lighting.relighting.lights[i].layer, "'" + path + "'");
        } catch (const Error& e) {
            print_error(Error::in_option(s.option, s.text, s.offset, e.what()));
            ok = false;
        }
    }
    if (!ok) return std::nullopt;
    Plan result;
    try {
        result.relit = apply_relighting(p.rendered, lighting.relighting);
    } catch (const Error& e) {
        print_error(e);
        return std::nullopt;
    }
    try {
        result.scales = layer_scales(p.rendered, result.relit);
    } catch (const Error& e) {
        // A scale fails only for a light some setting changed: the last one
        // for it, which is the one that counts.
        const size_t failed = unscalable_layer(p.rendered, result.relit).value_or(p.rendered.size());
        for (size_t i = lighting.sources.size(); i-- > 0;)
            if (failed < p.rendered.size() && lighting.relighting.lights[i].layer == p.rendered[failed].layer) {
                const Source& s = lighting.sources[i];
                print_error(Error::in_option(s.option, s.text, s.offset, fmt::format("'{}': {}", path, e.what())));
                return std::nullopt;
            }
        print_error(e.within(fmt::format("'{}': ", path)));
        return std::nullopt;
    }
    return result;
}

bool same_file(const std::string& a, const std::string& b) {
    std::error_code ec1, ec2;
    const fs::path pa = fs::weakly_canonical(fs::absolute(a), ec1), pb = fs::weakly_canonical(fs::absolute(b), ec2);
    return !ec1 && !ec2 && pa == pb;
}

// The study's tiles: each light alone, all as rendered, each variant, and
// the -o lighting when the command line changes one.
std::vector<Lighting> study_tiles(const Prepared& p, const std::vector<Lighting>& variants,
                                  const std::optional<Lighting>& command) {
    std::vector<Lighting> tiles;
    for (size_t i = 0; i < p.rendered.size(); ++i)
        tiles.push_back(Lighting{p.rendered[i].layer, light_alone(p.rendered, i), {}, false});
    tiles.push_back(Lighting{"all", {}, {}, true});
    tiles.insert(tiles.end(), variants.begin(), variants.end());
    if (command) tiles.push_back(*command);
    return tiles;
}

// Reads `path` for a check before anything is written: what it cannot
// relight is bad input.
std::optional<Prepared> prepare_for_check(const std::string& path, const Limits& limits) {
    try {
        return prepare(path, true, limits);
    } catch (const Error& e) {
        print_error(e);
        return std::nullopt;
    }
}

int relight(const RelightCliOptions& o) {
    // The lightings, all read before anything else so that one run lists
    // every mistake in the options.
    bool syntax_ok = true;
    Lighting command{"relit", {}, {}, false};
    std::vector<Lighting> variants;
    auto attempt = [&](auto&& parse) {
        try {
            parse();
        } catch (const Error& e) {
            print_error(e);
            syntax_ok = false;
        }
    };
    for (const std::string& text : o.lights) attempt([&] { parse_light("--light", text, 0, text.size(), command); });
    if (o.ambient_given)
        attempt([&] { command.relighting.ambient_scale = parse_ambient("--ambient", o.ambient, 0, o.ambient.size()); });
    for (const std::string& text : o.variants) attempt([&] { variants.push_back(parse_variant(text)); });
    if (!syntax_ok) return kExitBadInput;
    const bool changed = !o.lights.empty() || o.ambient_given;

    if (o.outputs.empty() && o.study.empty())
        throw input_error("nothing to write: give -o OUTPUT, --study SHEET or both");
    if (!o.variants.empty() && o.study.empty())
        throw input_error("--variant makes a tile of the study; give --study SHEET too");
    const Limits limits = resolve_limits(o.limit_overrides);

    // The input files.
    const bool pattern = has_frame_field(o.input);
    std::vector<int> numbers;
    if (!pattern) {
        if (o.frames_given)
            throw input_error(
                fmt::format("--frames needs an input with a frame number (#### or %04d), and '{}' has none", o.input));
        numbers = {0};  // unused: the input is one file
    } else {
        numbers = frames_to_read(o.input, o.frames_given ? std::optional(o.frames) : std::nullopt, limits.frames);
    }
    auto input_path = [&](int n) { return pattern ? expand_frame_pattern(o.input, n) : o.input; };
    std::vector<int> missing;
    for (int n : numbers) {
        std::error_code ec;
        if (!fs::is_regular_file(input_path(n), ec)) missing.push_back(n);
    }
    if (!missing.empty()) {
        if (!pattern) throw input_error(fmt::format("cannot read '{}': no such file", o.input));
        throw input_error(fmt::format("{} of {} frames of '{}' are missing: {} (first: '{}'); nothing written",
                                      missing.size(), numbers.size(), o.input, ranges_text(missing),
                                      input_path(missing.front())));
    }
    const bool sequence = numbers.size() > 1;

    // The outputs, all checked before any is written.
    ImageOptions image_options;
    image_options.display = o.display;
    image_options.view = o.view;
    for (const std::string& out : o.outputs) {
        if (sequence && !has_frame_field(out))
            throw input_error(
                fmt::format("-o {} names one file for {} frames; put #### or %04d in it for the frame number", out,
                            numbers.size()));
        if (!pattern && has_frame_field(out))
            throw input_error(fmt::format("-o {} has a frame number, but the input '{}' is one file", out, o.input));
        check_layered_output(expand_frame_pattern(out, numbers.front()), image_options);
        for (int n : numbers)
            if (same_file(expand_frame_pattern(out, n), input_path(n)))
                throw input_error(fmt::format("-o {} would overwrite its input '{}'; write the relit image elsewhere",
                                              out, input_path(n)));
    }
    ContactSheetOptions sheet_options;
    sheet_options.columns = o.columns;
    sheet_options.tile_width = o.tile_width;
    sheet_options.display = o.display;
    sheet_options.view = o.view;
    if (!o.study.empty()) {
        if (sequence)
            throw input_error(
                fmt::format("--study makes a sheet of one image, and '{}' names {} frames; choose one with --frames",
                            o.input, numbers.size()));
        check_contact_sheet_output(o.study, sheet_options);
    }

    // Every frame's header against every lighting, before any pixel is read:
    // bad input writes nothing. Each lighting reports its own problems.
    const std::optional<Lighting> command_tile = changed ? std::optional<Lighting>(command) : std::nullopt;
    auto plan_all = [&](const Prepared& p, const std::string& path) {
        std::optional<Plan> planned = plan(p, path, command);
        bool ok = planned.has_value();
        if (!o.study.empty())
            for (const Lighting& v : variants) ok = plan(p, path, v).has_value() && ok;
        return ok ? planned : std::nullopt;
    };
    for (int n : numbers) {
        const std::optional<Prepared> p = prepare_for_check(input_path(n), limits);
        if (!p || !plan_all(*p, input_path(n))) return kExitBadInput;
    }

    // One frame at a time: read, study, recombine, write.
    std::vector<int> failed;
    for (int n : numbers) {
        const std::string path = input_path(n);
        Prepared p;
        // Checked again: the file may have changed since its header was read.
        try {
            p = prepare(path, false, limits);
        } catch (const Error& e) {
            print_error(e);
            failed.push_back(n);
            continue;
        }
        const std::optional<Plan> planned = plan_all(p, path);
        if (!planned) {
            failed.push_back(n);
            continue;
        }
        const size_t count = p.image.pixel_count(), nch = p.image.channels.size();
        bool frame_ok = true;
        if (!o.study.empty()) {
            std::vector<ContactSheetFrame> tiles;
            for (const Lighting& t : study_tiles(p, variants, command_tile)) {
                ContactSheetFrame f;
                f.label = t.label;
                f.make = [&p, t, count, nch, path]() {
                    LinearPicture pic;
                    pic.width = p.image.width;
                    pic.height = p.image.height;
                    if (t.as_rendered) {
                        pic.rgba.resize(count * 4);
                        for (size_t q = 0; q < count; ++q) {
                            const float* px = &p.image.pixels[q * nch];
                            for (int c = 0; c < 3; ++c) pic.rgba[4 * q + c] = px[p.channels.beauty[c]];
                            pic.rgba[4 * q + 3] = p.channels.alpha >= 0 ? px[p.channels.alpha] : 1.0f;
                        }
                        return pic;
                    }
                    const std::vector<LightRecord> lights = apply_relighting(p.rendered, t.relighting);
                    LayerScales s;
                    try {
                        s = layer_scales(p.rendered, lights);
                    } catch (const Error& e) {
                        throw e.within(fmt::format("'{}': ", path));
                    }
                    pic.rgba = relit_beauty(p.image.pixels.data(), count, nch, p.channels, s);
                    return pic;
                };
                tiles.push_back(std::move(f));
            }
            try {
                write_contact_sheet(tiles, sheet_options, o.study);
                if (!o.quiet) std::printf("wrote %s (%zu tiles)\n", o.study.c_str(), tiles.size());
            } catch (const Error& e) {
                print_error(e);
                frame_ok = false;
            }
        }
        if (!o.outputs.empty()) {
            relight_pixels(p.image.pixels.data(), count, nch, p.channels, planned->scales);
            // What the layers now hold, so that the output can itself be relit.
            // The render's fingerprint does not describe relit pixels: a
            // render --resume must not take a relit image for its own frame.
            p.image.replaced_strings = {{"peabody:lights", lights_to_text(planned->relit)},
                                        {"peabody:fingerprint", ""}};
            for (const std::string& out : o.outputs) {
                const std::string target = pattern ? expand_frame_pattern(out, n) : out;
                try {
                    write_layered_image(target, p.image, image_options);
                    if (!o.quiet) std::printf("wrote %s\n", target.c_str());
                } catch (const Error& e) {
                    print_error(sequence ? e.within(fmt::format("frame {}: ", n)) : e);
                    frame_ok = false;
                }
            }
        }
        if (!frame_ok) failed.push_back(n);
    }
    std::fflush(stdout);
    if (failed.empty()) return kExitOk;
    if (sequence)
        print_error(Error(
            fmt::format("{} frame{} failed: {}", failed.size(), failed.size() == 1 ? "" : "s", ranges_text(failed))));
    return kExitFailure;
}

}  // namespace

int run_relight(const RelightCliOptions& o) {
    return run_reporting(kPrefix, [&] { return relight(o); });
}

}  // namespace peabody::cli
