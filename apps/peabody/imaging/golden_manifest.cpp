#include "golden_manifest.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <regex>

#include "core/file_io.h"
#include "core/suggest.h"
#include "motion/frame_list.h"
#include "render/embree_device.h"

namespace peabody::cli {

namespace {

using Json = nlohmann::ordered_json;

// Manifests are small; anything past this is not one.
constexpr uint64_t kMaxManifestBytes = 1 << 20;

// Positions in the manifest's text. nlohmann's tree keeps none, so a value's
// position is found from its key: every key of the format is spelt once in
// the whole schema, and a manifest holds each at most once.
class ManifestText {
public:
    ManifestText(SourceManager& sources, DiagnosticSink& sink, const std::string& path, const std::string& text)
        : sink_(sink), text_(text) {
        const uint32_t file = sources.add_file(path, text);
        inclusion_ = sources.add_inclusion(file, InclusionKind::Root, SourceLoc{});
    }

    SourceLoc at(size_t offset) const {
        return SourceLoc{inclusion_, static_cast<uint32_t>(std::min(offset, text_.size()))};
    }

    // Where `key` is written (its opening quote), or the start of the file.
    SourceLoc key_of(const std::string& key) const { return at(find_key(key).first); }

    // Where the value of `key` begins, or the start of the file.
    SourceLoc value_of(const std::string& key) const { return at(find_key(key).second); }

    void error(SourceLoc loc, std::string message) { sink_.error(loc, std::move(message)); }

private:
    // The offsets of `"key"` followed by a colon, and of the value after it.
    std::pair<size_t, size_t> find_key(const std::string& key) const {
        const std::string quoted = "\"" + key + "\"";
        for (size_t at = text_.find(quoted); at != std::string::npos; at = text_.find(quoted, at + 1)) {
            size_t i = text_.find_first_not_of(" \t\r\n", at + quoted.size());
            if (i == std::string::npos || text_[i] != ':') continue;
            i = text_.find_first_not_of(" \t\r\n", i + 1);
            return {at, i == std::string::npos ? text_.size() : i};
        }
        return {0, 0};
    }

    DiagnosticSink& sink_;
    const std::string& text_;
    uint32_t inclusion_ = 0;
};

// Reads one object's members into `fields`, refusing unknown keys.
struct Field {
    const char* key;
    bool required;
    std::function<bool(const Json&)> read;  // false: a wrong value (reported by read)
};

void read_object(const Json& object, const std::string& name, std::vector<Field> fields, ManifestText& text,
                 SourceLoc object_loc, bool& ok) {
    if (!object.is_object()) {
        text.error(object_loc, fmt::format("{} must be an object {{ ... }}", name));
        ok = false;
        return;
    }
    std::vector<std::string_view> known;
    for (const Field& f : fields) known.push_back(f.key);
    bool unknown = false;
    for (const auto& [key, value] : object.items()) {
        auto it = std::find_if(fields.begin(), fields.end(), [&](const Field& f) { return key == f.key; });
        if (it == fields.end()) {
            std::string known_list;
            for (const Field& f : fields) known_list += fmt::format("{}\"{}\"", known_list.empty() ? "" : ", ", f.key);
            text.error(text.key_of(key), fmt::format("unknown key \"{}\" in {} (known: {}){}", key, name, known_list,
                                                       did_you_mean(key, known)));
            ok = false;
            unknown = true;
            continue;
        }
        if (!it->read(value)) ok = false;
    }
    // A misspelt key is reported once, not again as the key it stood for.
    if (unknown) return;
    for (const Field& f : fields)
        if (f.required && !object.contains(f.key)) {
            text.error(object_loc, fmt::format("{} has no \"{}\"", name, f.key));
            ok = false;
        }
}

}  // namespace

std::string compact_frame_list(const std::vector<int>& frames) {
    std::string out;
    for (size_t i = 0; i < frames.size();) {
        size_t j = i;
        while (j + 1 < frames.size() && static_cast<long long>(frames[j + 1]) == static_cast<long long>(frames[j]) + 1) ++j;
        out += (out.empty() ? "" : ",") + (j == i ? fmt::format("{}", frames[i]) : fmt::format("{}-{}", frames[i], frames[j]));
        i = j + 1;
    }
    return out;
}

std::optional<GoldenManifest> read_golden_manifest(const std::string& path, SourceManager& sources,
                                                   DiagnosticSink& sink) {
    auto read = read_file(path, kMaxManifestBytes);
    if (auto* e = std::get_if<FileReadError>(&read)) {
        sink.file_error(path, fmt::format("cannot read the golden manifest '{}': {} (peabody golden record writes it)",
                                          path, e->message));
        return std::nullopt;
    }
    const std::string& bytes = std::get<std::string>(read);
    ManifestText text(sources, sink, path, bytes);
    Json json;
    try {
        json = Json::parse(bytes);
    } catch (const Json::parse_error& e) {
        // e.byte is 1-based: the last byte of the token the parser refused.
        // The caret goes to the token's start.
        size_t at = std::min<size_t>(e.byte > 0 ? e.byte - 1 : 0, bytes.empty() ? 0 : bytes.size() - 1);
        if (!bytes.empty() && bytes[at] == '"') {
            while (at > 0 && !(bytes[at - 1] == '"' && (at < 2 || bytes[at - 2] != '\\'))) --at;
            if (at > 0) --at;
        } else {
            while (at > 0 && (std::isalnum(static_cast<unsigned char>(bytes[at - 1])) || bytes[at - 1] == '.' ||
                              bytes[at - 1] == '-' || bytes[at - 1] == '+'))
                --at;
        }
        std::string what = e.what();
        if (size_t colon = what.rfind(": "); colon != std::string::npos) what = what.substr(colon + 2);
        text.error(text.at(at), "the manifest is not valid JSON: " + what);
        return std::nullopt;
    }

    GoldenManifest m;
    bool ok = true;
    auto number = [&](const char* key, double lo, double hi, double& out) {
        return [&text, key, lo, hi, out = &out](const Json& v) {
            if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < lo || v.get<double>() > hi) {
                text.error(text.value_of(key), fmt::format("\"{}\" must be a number from {} to {}", key, lo, hi));
                return false;
            }
            *out = v.get<double>();
            return true;
        };
    };
    auto whole = [&](const char* key, long long lo, long long hi, int& out) {
        return [&text, key, lo, hi, out = &out](const Json& v) {
            if (!v.is_number_integer() || v.get<long long>() < lo || v.get<long long>() > hi) {
                text.error(text.value_of(key), fmt::format("\"{}\" must be a whole number from {} to {}", key, lo, hi));
                return false;
            }
            *out = static_cast<int>(v.get<long long>());
            return true;
        };
    };
    auto string = [&](const char* key, std::string& out) {
        return [&text, key, out = &out](const Json& v) {
            if (!v.is_string() || v.get<std::string>().empty()) {
                text.error(text.value_of(key), fmt::format("\"{}\" must be a non-empty string", key));
                return false;
            }
            *out = v.get<std::string>();
            return true;
        };
    };
    auto optional_string = [&](const char* key, std::optional<std::string>& out) {
        return [&string, key, out = &out](const Json& v) {
            std::string s;
            if (!string(key, s)(v)) return false;
            *out = s;
            return true;
        };
    };

    GoldenRenderSettings& r = m.render;
    double fov = 0;
    std::string frames_text;
    read_object(
        json, "the manifest",
        {
            {"format", true,
             [&](const Json& v) {
                 if (!whole("format", 1, 1000000, m.format)(v)) return false;
                 if (m.format > kGoldenFormat) {
                     text.error(text.value_of("format"),
                                fmt::format("the manifest is format {}; this peabody reads format {} (a newer peabody "
                                            "wrote it)",
                                            m.format, kGoldenFormat));
                     return false;
                 }
                 return true;
             }},
            {"peabody", true, string("peabody", m.peabody_version)},
            {"embree", false, string("embree", m.embree_version)},
            {"embree_isa", false,
             [&](const Json& v) {
                 if (!string("embree_isa", m.embree_isa)(v)) return false;
                 for (const char* isa : kEmbreeIsas)
                     if (m.embree_isa == isa) return true;
                 std::vector<std::string> quoted;
                 for (const char* isa : kEmbreeIsas) quoted.push_back(fmt::format("\"{}\"", isa));
                 text.error(text.value_of("embree_isa"),
                            fmt::format("\"embree_isa\" must be {}, not \"{}\"", or_list(quoted), m.embree_isa));
                 return false;
             }},
            {"scene", true, string("scene", m.scene)},
            {"render", true,
             [&](const Json& v) {
                 bool render_ok = true;
                 read_object(v, "\"render\"",
                             {
                                 {"res", true,
                                  [&](const Json& s) {
                                      if (!string("res", r.resolution)(s)) return false;
                                      static const std::regex kRes("[0-9]+x[0-9]+");
                                      if (std::regex_match(r.resolution, kRes)) return true;
                                      text.error(text.value_of("res"), "\"res\" must be WIDTHxHEIGHT, such as \"320x240\"");
                                      return false;
                                  }},
                                 {"spp", true, whole("spp", 1, 1 << 30, r.spp)},
                                 {"fps", true, number("fps", 1e-3, 1e6, r.fps)},
                                 {"camera", false, optional_string("camera", r.camera)},
                                 {"camera_xform", false, optional_string("camera_xform", r.camera_xform)},
                                 {"fov", false,
                                  [&](const Json& s) {
                                      if (!number("fov", 0.001, 179, fov)(s)) return false;
                                      r.fov_deg = fov;
                                      return true;
                                  }},
                                 {"falloff", true,
                                  [&](const Json& s) {
                                      if (!string("falloff", r.falloff)(s)) return false;
                                      if (r.falloff == "none" || r.falloff == "inverse-square") return true;
                                      text.error(text.value_of("falloff"),
                                                 "\"falloff\" must be \"none\" or \"inverse-square\"" +
                                                     did_you_mean(r.falloff, {"none", "inverse-square"}));
                                      return false;
                                  }},
                                 {"float", true,
                                  [&](const Json& s) {
                                      if (!s.is_boolean()) {
                                          text.error(text.value_of("float"), "\"float\" must be true or false");
                                          return false;
                                      }
                                      r.float_exr = s.get<bool>();
                                      return true;
                                  }},
                             },
                             text, text.value_of("render"), render_ok);
                 return render_ok;
             }},
            {"frames", true,
             [&](const Json& v) {
                 if (!string("frames", frames_text)(v)) return false;
                 FrameList list = parse_frame_list(frames_text);
                 if (!list.ok()) {
                     // Inside the string: past its opening quote.
                     SourceLoc at = text.value_of("frames");
                     at.offset += static_cast<uint32_t>(1 + list.error_offset);
                     text.error(at, list.error);
                     return false;
                 }
                 m.frames = list.frames;
                 return true;
             }},
            {"files", true,
             [&](const Json& v) {
                 if (!string("files", m.files)(v)) return false;
                 if (m.files.find('/') == std::string::npos && m.files.find("####") != std::string::npos) return true;
                 text.error(text.value_of("files"),
                            "\"files\" must be a file name in the manifest's folder with #### for the frame number");
                 return false;
             }},
            {"thresholds", true,
             [&](const Json& v) {
                 bool thresholds_ok = true;
                 CompareThresholds& t = m.thresholds;
                 read_object(v, "\"thresholds\"",
                             {
                                 {"value", true, number("value", 0, 1e30, t.value)},
                                 {"failing_fraction", true, number("failing_fraction", 0, 1, t.failing_fraction)},
                                 {"max_error", true, number("max_error", 0, 1e30, t.max_error)},
                             },
                             text, text.value_of("thresholds"), thresholds_ok);
                 return thresholds_ok;
             }},
        },
        text, text.at(0), ok);
    if (!ok) return std::nullopt;
    return m;
}

std::string golden_manifest_text(const GoldenManifest& m) {
    Json render;
    render["res"] = m.render.resolution;
    render["spp"] = m.render.spp;
    render["fps"] = m.render.fps;
    if (m.render.camera) render["camera"] = *m.render.camera;
    if (m.render.camera_xform) render["camera_xform"] = *m.render.camera_xform;
    if (m.render.fov_deg) render["fov"] = *m.render.fov_deg;
    render["falloff"] = m.render.falloff;
    render["float"] = m.render.float_exr;
    Json j;
    j["format"] = m.format;
    j["peabody"] = m.peabody_version;
    if (!m.embree_version.empty()) j["embree"] = m.embree_version;
    if (!m.embree_isa.empty()) j["embree_isa"] = m.embree_isa;
    j["scene"] = m.scene;
    j["render"] = render;
    j["frames"] = compact_frame_list(m.frames);
    j["files"] = m.files;
    j["thresholds"] = {{"value", m.thresholds.value},
                       {"failing_fraction", m.thresholds.failing_fraction},
                       {"max_error", m.thresholds.max_error}};
    return j.dump(2) + "\n";
}

}  // namespace peabody::cli
