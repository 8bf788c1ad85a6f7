// The numbers a captured posture writes for a figure's pose (docs/posture.md):
// each the shortest decimal that keeps the pose, read back, within
// kPostureTolerance of the pose captured. So a pose made of exact angles
// reads `90deg`, not the `89.99999999999999deg` its rotation decomposes to.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "core/posing.h"
#include "core/scene.h"
#include "core/transform.h"

namespace peabody {

// How far the pose read back from a posture may be from the pose captured:
// every entry of the figure's location and of every segment's and site's
// global transform. For the translation entries that is centimetres; for
// the rotation entries, how far a point 1 cm along an axis may move.
inline constexpr double kPostureTolerance = 1e-9;

// A number as the posture writes it: its digits, a sign, and the factor of
// the unit written after it.
struct WrittenNumber {
    std::string digits = "0";  // "45", "7.071067812", "1e-05": no sign
    bool negative = false;     // written with a minus before it
    double factor = 1.0;       // the unit's to_internal (the degree for "deg", 1 for "cm" and bare numbers)
    // The value the posture reads back: the digits times the unit, as the
    // lexer reads them, negated as the evaluator negates.
    double value() const;
};

// `xyz(a, b, c) * trans(x, y, z)`: numbers a, b, c in deg, then x, y, z in cm.
struct WrittenTransform {
    std::array<WrittenNumber, 6> numbers;
    bool has_rotation() const;  // a, b or c is written other than 0
    Transform value() const;    // read back as the evaluator does; just trans(...) without rotation
};

// The pose of one figure as its posture writes it.
struct WrittenPose {
    WrittenTransform location;
    std::vector<std::vector<WrittenNumber>> joint_values;  // by joint: one per degree of freedom (typed joints)
    std::vector<WrittenTransform> joint_transforms;        // by joint: the displacement of a joint without type
    std::vector<WrittenTransform> site_locations;          // by FigureState::moved_sites
};

// The numbers for figure `f` in `state`. Value k of the n that place the
// figure (in the order written: location, joints, sites) gets the fewest
// significant digits (0 first, then 1 to 17) that keep the pose, with the
// values before it already shortened and those after it exact, within
// k/n of kPostureTolerance: so no value spends another's share, and with the
// last the whole pose is within the tolerance. The pose is computed as the
// posture reads it back (posing.h with the numbers read as the loader reads
// them), so the bound holds for the file, not just for the arithmetic here.
WrittenPose written_pose(const Figure& f, const FigureState& state);

// `value` with the shortest digits that read back exactly (through `factor`;
// as written_pose's numbers do for what is not pose, such as a colour).
WrittenNumber written_exactly(double value, double factor = 1.0);

// The shortest decimal text d such that d * to_internal == value (as the
// lexer reads `d` followed by a unit of that factor), for value >= 0.
std::string shortest_decimal(double value, double to_internal = 1.0);

}  // namespace peabody
