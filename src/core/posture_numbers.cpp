#include "core/posture_numbers.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>

#include <fmt/format.h>

#include "core/units.h"

namespace peabody {

std::string shortest_decimal(double value, double to_internal) {
    // The first precision whose rounding reads back exactly; fmt's "{}" then
    // spells that double in its shortest form (30, not 29.999999999999996).
    const double user = value / to_internal;
    for (int digits = 1; digits <= 17; ++digits) {
        const double d = std::strtod(fmt::format("{:.{}g}", user, digits).c_str(), nullptr);
        if (d * to_internal == value) return fmt::format("{}", d);
    }
    // No decimal reads back exactly through the unit: the nearest, off by
    // one rounding at most.
    return fmt::format("{}", user);
}

double WrittenNumber::value() const {
    // The lexer reads the digits correctly rounded (fast_float, as strtod)
    // and multiplies by the unit's factor; a minus is a negation of that.
    const double v = std::strtod(digits.c_str(), nullptr) * factor;
    return negative ? -v : v;
}

bool WrittenTransform::has_rotation() const {
    return numbers[0].digits != "0" || numbers[1].digits != "0" || numbers[2].digits != "0";
}

Transform WrittenTransform::value() const {
    const Transform t = translate(numbers[3].value(), numbers[4].value(), numbers[5].value());
    if (!has_rotation()) return t;
    return xyz(numbers[0].value(), numbers[1].value(), numbers[2].value()) * t;
}

WrittenNumber written_exactly(double value, double factor) {
    WrittenNumber n;
    n.factor = factor;
    if (value == 0) return n;  // -0 too: written 0
    n.negative = value < 0;
    n.digits = shortest_decimal(std::abs(value), factor);
    return n;
}

namespace {

double degree() { return find_unit("deg")->to_internal; }
double centimetre() { return find_unit("cm")->to_internal; }

WrittenTransform transform_written_exactly(const Transform& m) {
    const XyzTrans d = decompose_xyz_trans(m);
    return WrittenTransform{{written_exactly(d.a, degree()), written_exactly(d.b, degree()),
                             written_exactly(d.c, degree()), written_exactly(d.translation.x, centimetre()),
                             written_exactly(d.translation.y, centimetre()),
                             written_exactly(d.translation.z, centimetre())}};
}

double max_difference(const Transform& a, const Transform& b) {
    double worst = 0;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) worst = std::max(worst, std::abs(a[r][c] - b[r][c]));
    return worst;
}

// The figure's placement in a state, everything the tolerance bounds.
struct Placement {
    Transform location;
    std::vector<Transform> frames;  // each segment's global transform, then each site's
};

Placement place(const Figure& f, const FigureState& state) {
    Placement p{state.location, pose_figure(f, state)};
    for (size_t i = 0; i < f.segments.size(); ++i)
        for (size_t k = 0; k < f.segments[i].sites.size(); ++k)
            p.frames.push_back(
                site_location(f.segments[i], static_cast<int>(i), static_cast<int>(k), state) * p.frames[i]);
    return p;
}

double difference(const Placement& a, const Placement& b) {
    double worst = max_difference(a.location, b.location);
    for (size_t i = 0; i < a.frames.size(); ++i) worst = std::max(worst, max_difference(a.frames[i], b.frames[i]));
    return worst;
}

// One number that places the figure: where it is written, its value as
// captured, and how the trial state takes it up.
struct Slot {
    WrittenNumber* number;
    double captured;
    std::function<void()> apply;
};

// `user` (>= 0) with `digits` significant digits, spelt shortest.
std::string with_digits(double user, int digits) {
    return fmt::format("{}", std::strtod(fmt::format("{:.{}g}", user, digits).c_str(), nullptr));
}

}  // namespace

WrittenPose written_pose(const Figure& f, const FigureState& state) {
    WrittenPose w;
    const XyzTrans loc = decompose_xyz_trans(state.location);
    w.location = transform_written_exactly(state.location);
    w.joint_values.resize(f.joints.size());
    w.joint_transforms.resize(f.joints.size());
    auto captured_of = [](const XyzTrans& d) {
        return std::array<double, 6>{d.a, d.b, d.c, d.translation.x, d.translation.y, d.translation.z};
    };
    FigureState trial = state;
    for (size_t i = 0; i < f.joints.size(); ++i) {
        const Joint& j = f.joints[i];
        if (j.has_type) {
            trial.joints[i].values.resize(j.type.size(), 0.0);
            for (size_t k = 0; k < j.type.size(); ++k)
                w.joint_values[i].push_back(
                    written_exactly(trial.joints[i].values[k], j.type[k].translation ? centimetre() : degree()));
        } else {
            w.joint_transforms[i] = transform_written_exactly(state.joints[i].free_transform);
        }
    }
    for (const SiteMove& m : state.moved_sites) w.site_locations.push_back(transform_written_exactly(m.location));

    // The numbers in the order the posture writes them, each with the part
    // of the trial state it sets. (w is complete: the pointers stay valid.)
    std::vector<Slot> slots;
    auto transform_slots = [&](WrittenTransform& t, const XyzTrans& d, std::function<void()> apply) {
        const std::array<double, 6> values = captured_of(d);
        for (size_t n = 0; n < 6; ++n) slots.push_back(Slot{&t.numbers[n], values[n], apply});
    };
    transform_slots(w.location, loc, [&] { trial.location = w.location.value(); });
    for (size_t i = 0; i < f.joints.size(); ++i) {
        if (f.joints[i].has_type) {
            for (size_t k = 0; k < w.joint_values[i].size(); ++k)
                slots.push_back(Slot{&w.joint_values[i][k], trial.joints[i].values[k],
                                     [&, i, k] { trial.joints[i].values[k] = w.joint_values[i][k].value(); }});
        } else {
            transform_slots(w.joint_transforms[i], decompose_xyz_trans(state.joints[i].free_transform),
                            [&, i] { trial.joints[i].free_transform = w.joint_transforms[i].value(); });
        }
    }
    for (size_t m = 0; m < state.moved_sites.size(); ++m)
        transform_slots(w.site_locations[m], decompose_xyz_trans(state.moved_sites[m].location),
                        [&, m] { trial.moved_sites[m].location = w.site_locations[m].value(); });

    // The trial starts as the posture with every number exact, which reads
    // back to the captured pose to rounding (or, for a transform that is
    // not rigid, to what xyz * trans can say: then nothing is shortened
    // below its exact spelling, as nothing fits the shares).
    for (const Slot& s : slots) s.apply();
    const Placement captured = place(f, state);
    const size_t n = slots.size();
    for (size_t k = 0; k < n; ++k) {
        Slot& s = slots[k];
        const WrittenNumber exact = *s.number;
        const double budget = kPostureTolerance * static_cast<double>(k + 1) / static_cast<double>(n);
        const double user = std::abs(s.captured) / exact.factor;
        bool shortened = false;
        for (int digits = 0; digits <= 17 && !shortened; ++digits) {
            WrittenNumber candidate = exact;
            candidate.digits = digits == 0 ? std::string("0") : with_digits(user, digits);
            if (candidate.digits == exact.digits) break;  // nothing shorter fits: the exact spelling
            candidate.negative = s.captured < 0 && candidate.digits != "0";
            *s.number = candidate;
            s.apply();
            shortened = difference(place(f, trial), captured) <= budget;
        }
        if (!shortened) {
            *s.number = exact;
            s.apply();
        }
    }
    return w;
}

}  // namespace peabody
