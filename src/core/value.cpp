#include "core/value.h"

#include <fmt/format.h>

namespace peabody {

std::string Reference::str() const { return join_dotted(path); }

std::string value_phrase(const Value& v) {
    switch (v.kind) {
        case ValueKind::Number: return dim_phrase(v.dim);
        case ValueKind::String: return "a string";
        case ValueKind::Vector: return fmt::format("a vector of {} values", v.items.size());
        case ValueKind::Matrix: return "a transform";
        case ValueKind::Reference: return fmt::format("a {} reference", cast_kind_name(v.ref.kind));
        case ValueKind::JointType: return "a joint type";
        case ValueKind::Unbound: return "a parameter without a value";
    }
    return "a value";
}

static std::string format_number(double v, Dim d) {
    if (d == Dim::angle_dim()) return fmt::format("{:g}deg", v / kDegree);
    if (d == Dim::distance()) return fmt::format("{:g}cm", v);
    if (d == Dim::time_dim()) return fmt::format("{:g}sec", v);
    return fmt::format("{:g}", v);
}

std::string format_joint_type(const std::vector<JointPrimitive>& prims) {
    std::string s;
    for (size_t i = 0; i < prims.size(); ++i) {
        const JointPrimitive& p = prims[i];
        int axis[3] = {0, 0, 0};
        axis[p.axis] = p.sign;
        if (i) s += " * ";
        s += fmt::format("{}({},{},{})", p.translation ? 'T' : 'R', axis[0], axis[1], axis[2]);
    }
    return s;
}

std::string format_value(const Value& v) {
    switch (v.kind) {
        case ValueKind::Number: return format_number(v.number, v.dim);
        case ValueKind::String: return fmt::format("\"{}\"", v.text);
        case ValueKind::Vector: {
            std::string s = "(";
            for (size_t i = 0; i < v.items.size(); ++i) {
                if (i) s += ", ";
                s += format_value(v.items[i]);
            }
            return s + ")";
        }
        case ValueKind::Matrix: return "a transform";
        case ValueKind::Reference: return fmt::format("({}){}", cast_kind_name(v.ref.kind), v.ref.str());
        case ValueKind::JointType: return format_joint_type(v.primitives);
        case ValueKind::Unbound: return "?";
    }
    return "?";
}

}  // namespace peabody
