// Values of peabody expressions (A.2.1).
//
// A value is a number with a dimension, a string, a vector of any values, a
// transform, a reference to a construct (from a typecast or siteref/...), or
// a joint type (a product of R and T primitives, A.3.5.1). A parameter of a
// file checked on its own holds no value: it is Unbound, and evaluating it
// throws UnboundValue (evaluate.h).
#pragma once

#include <string>
#include <vector>

#include "core/ast.h"
#include "core/transform.h"
#include "core/units.h"

namespace peabody {

enum class ValueKind { Number, String, Vector, Matrix, Reference, JointType, Unbound };

// One degree of freedom of a joint type: R(axis) or T(axis) over a signed
// coordinate axis.
struct JointPrimitive {
    bool translation = false;  // T instead of R
    int axis = 0;              // 0 = x, 1 = y, 2 = z
    int sign = 1;              // +1 or -1
    bool operator==(const JointPrimitive&) const = default;
};

// A reference to a construct by name, resolved when the scene is complete.
// `path` is as written, relative to `figure` when that is set (siteref etc.).
struct Reference {
    CastKind kind = CastKind::Site;
    std::vector<std::string> path;
    std::string str() const;
};

struct Value {
    ValueKind kind = ValueKind::Number;
    SourceLoc loc;
    double number = 0;  // Number, in internal units
    Dim dim;            // Number
    std::string text;   // String
    std::vector<Value> items;  // Vector
    Transform matrix;          // Transform
    Reference ref;             // Reference
    std::vector<JointPrimitive> primitives;  // JointType

    static Value make_number(double v, Dim d, SourceLoc loc) {
        Value x;
        x.kind = ValueKind::Number;
        x.number = v;
        x.dim = d;
        x.loc = loc;
        return x;
    }
    static Value make_string(std::string s, SourceLoc loc) {
        Value x;
        x.kind = ValueKind::String;
        x.text = std::move(s);
        x.loc = loc;
        return x;
    }
    static Value make_transform(const Transform& m, SourceLoc loc) {
        Value x;
        x.kind = ValueKind::Matrix;
        x.matrix = m;
        x.loc = loc;
        return x;
    }
};

// "a number", "a distance", "a string", "a transform", "a vector of 3 values", ...
std::string value_phrase(const Value& v);

// A short spelling of a value for messages: 90deg, 12.5cm, "x", (1, 2, 3).
std::string format_value(const Value& v);

// A joint type written back: R(0,0,1) * R(0,1,0).
std::string format_joint_type(const std::vector<JointPrimitive>& prims);

}  // namespace peabody
