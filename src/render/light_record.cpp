#include "render/light_record.h"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "core/error.h"

namespace peabody {

namespace {

using json = nlohmann::ordered_json;

// nlohmann's serializer writes a double as the shortest text that parses
// back to it (Grisu2), and its parser reads that text back exactly: the
// round trip is lossless, which relighting depends on.
json triplet(const Imath::V3d& v) { return json::array({v.x, v.y, v.z}); }

bool read_triplet(const json& j, Imath::V3d& v) {
    if (!j.is_array() || j.size() != 3) return false;
    for (size_t k = 0; k < 3; ++k) {
        if (!j[k].is_number()) return false;
        v[static_cast<int>(k)] = j[k].get<double>();
        if (!std::isfinite(v[static_cast<int>(k)])) return false;
    }
    return true;
}

}  // namespace

std::string lights_to_text(const std::vector<LightRecord>& lights) {
    json a = json::array();
    for (const LightRecord& l : lights)
        a.push_back(json{{"layer", l.layer}, {"color", triplet(l.color)}, {"ambient", triplet(l.ambient)}});
    // A name may hold any bytes (names come from files); invalid UTF-8
    // becomes U+FFFD rather than an exception, as in inspect --json.
    return a.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::vector<LightRecord> lights_from_text(const std::string& text) {
    std::vector<LightRecord> lights;
    const json a = json::parse(text, nullptr, false);
    if (a.is_discarded() || !a.is_array()) throw Error("it is not a JSON array");
    for (size_t i = 0; i < a.size(); ++i) {
        const json& o = a[i];
        LightRecord l;
        if (!o.is_object() || !o.contains("layer") || !o["layer"].is_string())
            throw Error(fmt::format("light {} has no layer name", i + 1));
        l.layer = o["layer"].get<std::string>();
        if (!o.contains("color") || !read_triplet(o["color"], l.color))
            throw Error(fmt::format("light '{}' has no colour of three finite numbers", l.layer));
        if (!o.contains("ambient") || !read_triplet(o["ambient"], l.ambient))
            throw Error(fmt::format("light '{}' has no ambient colour of three finite numbers", l.layer));
        for (const LightRecord& other : lights)
            if (other.layer == l.layer) throw Error(fmt::format("light '{}' is listed twice", l.layer));
        lights.push_back(std::move(l));
    }
    return lights;
}

}  // namespace peabody
