#include "core/units.h"

#include <array>
#include <cmath>

#include <fmt/format.h>

namespace peabody {

std::optional<Unit> find_unit(std::string_view name) {
    static constexpr std::array<Unit, 11> kUnits{{
        {"mm", {1, 0, 0}, 0.1},
        {"cm", {1, 0, 0}, 1.0},
        {"m", {1, 0, 0}, 100.0},
        {"in", {1, 0, 0}, 2.54},
        {"ft", {1, 0, 0}, 30.48},
        {"yd", {1, 0, 0}, 91.44},
        {"deg", {0, 1, 0}, kDegree},
        {"rad", {0, 1, 0}, 1.0},
        {"sec", {0, 0, 1}, 1.0},
        {"s", {0, 0, 1}, 1.0},
        {"ms", {0, 0, 1}, 0.001},
    }};
    for (const Unit& u : kUnits)
        if (u.name == name) return u;
    return std::nullopt;
}

double default_unit_factor(Dim d) {
    // cm and sec are the internal units already; only degrees need scaling.
    return std::pow(kDegree, d.angle);
}

std::string dim_phrase(Dim d) {
    if (d.bare()) return "a number";
    if (d == Dim::distance()) return "a distance";
    if (d == Dim::angle_dim()) return "an angle";
    if (d == Dim::time_dim()) return "a time";
    std::string s;
    auto part = [&](int e, const char* name) {
        if (e == 0) return;
        if (!s.empty()) s += "*";
        s += name;
        if (e != 1) s += fmt::format("^{}", e);
    };
    part(d.length, "distance");
    part(d.angle, "angle");
    part(d.time, "time");
    return "a value of dimension " + s;
}

}  // namespace peabody
