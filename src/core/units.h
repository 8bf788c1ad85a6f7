// Units and dimensions (reference A.2.2, docs/conventions.md "Units").
//
// Values carry a dimension as exponents of length, angle and time, so that
// `10cm / 5cm` is a pure number, `2 * 3cm` a distance and `11 / 24sec` an
// inverse time (an error where a time is expected). Internally distances are
// centimetres, angles radians and times seconds; a bare number takes the
// default unit (cm, deg, sec) of the place it is used.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace peabody {

struct Dim {
    int8_t length = 0;
    int8_t angle = 0;
    int8_t time = 0;

    bool bare() const { return length == 0 && angle == 0 && time == 0; }
    bool operator==(const Dim&) const = default;
    Dim operator*(const Dim& o) const {
        return {int8_t(length + o.length), int8_t(angle + o.angle), int8_t(time + o.time)};
    }
    Dim operator/(const Dim& o) const {
        return {int8_t(length - o.length), int8_t(angle - o.angle), int8_t(time - o.time)};
    }
    Dim pow(int n) const { return {int8_t(length * n), int8_t(angle * n), int8_t(time * n)}; }

    static Dim distance() { return {1, 0, 0}; }
    static Dim angle_dim() { return {0, 1, 0}; }
    static Dim time_dim() { return {0, 0, 1}; }
};

// "a distance", "an angle", "a time", "a number", "a distance^2", ...
std::string dim_phrase(Dim d);

struct Unit {
    std::string_view name;
    Dim dim;
    double to_internal;  // multiply a value in this unit to get cm / rad / sec
};

// The unit suffixes the lexer accepts: mm cm m in ft yd deg rad sec s ms.
std::optional<Unit> find_unit(std::string_view name);

// What a bare number means where a value of dimension `d` is expected: the
// factor from the default units (cm, deg, sec) to internal units.
double default_unit_factor(Dim d);

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegree = kPi / 180.0;

}  // namespace peabody
