#include "shot_setup.h"

#include <fmt/format.h>

#include <charconv>
#include <cstdint>
#include <utility>

#include "core/error.h"
#include "core/units.h"

namespace peabody::cli {

namespace {

// Limits (--limit resolution=, pixels=) keep a typo from asking for more
// memory than any machine has.
std::pair<int, int> parse_resolution(const std::string& text, const Limits& limits) {
    // Digits, an x, digits: no sign, no spaces, nothing after (a stream
    // would take "+640 x 480").
    long long w = 0, h = 0;
    const char* const end = text.data() + text.size();
    const auto [after_w, w_error] = std::from_chars(text.data(), end, w);
    const bool w_ok = w_error == std::errc() && after_w != end && (*after_w == 'x' || *after_w == 'X');
    const auto [after_h, h_error] =
        w_ok ? std::from_chars(after_w + 1, end, h) : std::from_chars_result{after_w, std::errc::invalid_argument};
    if (!w_ok || h_error != std::errc() || after_h != end || text.front() == '-' || after_w[1] == '-')
        throw input_error(fmt::format("--res: expected WIDTHxHEIGHT such as 1920x1080, not '{}'", text));
    const auto side = static_cast<long long>(limits.resolution);
    if (w < 1 || h < 1 || w > side || h > side)
        throw input_error(fmt::format("--res {}: each side must be 1 to {} pixels (the limit resolution)", text, side));
    if (static_cast<uint64_t>(w) * static_cast<uint64_t>(h) > limits.pixels)
        throw input_error(fmt::format("--res {}: the image has {} pixels, more than {} (the limit pixels)", text, w * h,
                                      limits.pixels));
    return {static_cast<int>(w), static_cast<int>(h)};
}

}  // namespace

ShotSettings read_shot_settings(const std::string& resolution, int spp, double fps, double fov_deg,
                                const std::string& falloff, const std::optional<std::string>& camera,
                                const std::optional<std::string>& camera_xform, const Limits& limits) {
    ShotSettings s;
    std::tie(s.width, s.height) = parse_resolution(resolution, limits);
    if (static_cast<uint64_t>(spp) > limits.spp)
        throw input_error(fmt::format("--spp {}: more than {} samples per pixel (the limit spp)", spp, limits.spp));
    s.spp = spp;
    s.fps = fps;
    if (camera && camera->empty()) throw input_error("--camera needs the name of a camera declared in the scene");
    if (camera_xform && camera_xform->empty())
        throw input_error("--camera-xform needs a transform, such as \"trans(0cm,150cm,400cm)\"");
    s.camera = camera.value_or("");
    s.fov = fov_deg > 0 ? fov_deg * kDegree : 0;
    s.falloff = falloff == "inverse-square" ? Falloff::InverseSquare : Falloff::None;
    return s;
}

std::string falloff_name(Falloff falloff) { return falloff == Falloff::InverseSquare ? "inverse-square" : "none"; }

std::unique_ptr<ShotRenderer> make_shot(ShotScene& scene, ShotSettings settings) {
    settings.camera_transform = scene.camera_transform();
    // A psurf on its own has no light by construction, and its default
    // headlight is what the user asked for: nothing to warn about.
    DiagnosticSink unheeded;
    return std::make_unique<ShotRenderer>(scene.scene(), scene.animation(), settings,
                                          scene.psurf_on_its_own() ? unheeded : scene.diagnostics());
}

}  // namespace peabody::cli
