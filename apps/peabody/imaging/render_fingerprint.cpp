#include "render_fingerprint.h"

#include <OpenImageIO/hash.h>
#include <fmt/format.h>

#include <cstdint>
#include <cstdlib>
#include <optional>
#include <string_view>
#include <variant>

#include "core/file_io.h"
#include "core/psurf_bps.h"
#include "core/version.h"
#include "shot_setup.h"

namespace peabody::cli {

namespace {

// A digest of a list of parts: FarmHash's Fingerprint64 (through
// OpenImageIO, as the images' own digests) of each part, chained with its
// length into the digest so far, so that no two different lists of parts
// give the same input.
class Digest {
public:
    Digest& add(std::string_view part) {
        const uint64_t chain[3] = {hash_, part.size(), OIIO::farmhash::Fingerprint64(part.data(), part.size())};
        hash_ = OIIO::farmhash::Fingerprint64(reinterpret_cast<const char*>(chain), sizeof chain);
        return *this;
    }
    std::string hex() const { return fmt::format("{:016x}", hash_); }

private:
    uint64_t hash_ = 0;
};

}  // namespace

std::vector<std::string> render_fingerprints(const ShotRenderer& shot, const ImageOptions& image,
                                             const std::vector<std::string>& outputs, const SourceManager& sources,
                                             const Scene& scene) {
    // What every file depends on, digested once: the scene's files can be
    // large.
    const ShotSettings& s = shot.settings();
    Digest common;
    common.add(kVersion);
    common.add(
        fmt::format("res {}x{} spp {} fps {} falloff {}", s.width, s.height, s.spp, s.fps, falloff_name(s.falloff)));
    const ShotCamera& camera = shot.camera();
    std::string view =
        fmt::format("camera {} {} {} fov {}", static_cast<int>(camera.kind), camera.index, camera.name, camera.fov);
    if (camera.kind == ShotCamera::Fixed)
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) view += fmt::format(" {}", camera.fixed[r][c]);
    common.add(view);
    std::vector<bool> seen;
    for (size_t i = 0; i < sources.inclusion_count(); ++i) {
        const uint32_t file = sources.inclusion(static_cast<uint32_t>(i)).file;
        if (file >= seen.size()) seen.resize(file + 1, false);
        if (seen[file]) continue;
        seen[file] = true;
        common.add(sources.file(file).text);
    }
    for (const PsurfEntry& p : scene.psurfs) common.add(p.psurf ? encode_bps(*p.psurf) : std::string());

    // Then what only some kinds of file depend on, so that an output's
    // bytes are the same whatever the other outputs of the run are.
    const AovSelection& aovs = s.aovs;
    Digest layered = common;
    layered.add(fmt::format("layers: aovs {}{}{}{}{}{}{} float {} compression {}", aovs.z, aovs.normal, aovs.albedo,
                            aovs.ids, aovs.ambient, aovs.unlit, aovs.lights, image.float_exr, image.compression));
    Digest linear = common;
    linear.add("scene-linear");
    std::optional<Digest> display;  // the OpenColorIO config is read only when an output needs it
    std::vector<std::string> fingerprints;
    for (const std::string& output : outputs) {
        if (holds_layers(output)) {
            fingerprints.push_back(layered.hex());
        } else if (is_scene_linear_format(output)) {
            fingerprints.push_back(linear.hex());
        } else {
            if (!display) {
                // The config counts by content, so that nodes mounting it
                // at different paths agree.
                display = common;
                display->add(fmt::format("display-referred: display {} view {}", image.display, image.view));
                std::string config = "built-in";
                if (const char* ocio = std::getenv("OCIO")) {
                    auto read = read_file(ocio);
                    config = std::holds_alternative<std::string>(read) ? std::get<std::string>(read)
                                                                       : fmt::format("unread {}", ocio);
                }
                display->add(config);
            }
            fingerprints.push_back(display->hex());
        }
    }
    return fingerprints;
}

}  // namespace peabody::cli
