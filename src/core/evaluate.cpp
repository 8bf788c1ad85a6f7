#include "core/evaluate.h"

#include <fmt/format.h>

#include <cctype>
#include <cmath>

#include "core/limits.h"

namespace peabody {

const Value* Scope::find(const std::string& name) const {
    for (const Scope* s = this; s; s = s->parent) {
        auto it = s->variables.find(name);
        if (it != s->variables.end()) return &it->second;
    }
    return nullptr;
}

void Scope::assign(const std::string& name, Value v) { variables[name] = std::move(v); }

Value unbound_value(SourceLoc loc) {
    Value v;
    v.kind = ValueKind::Unbound;
    v.loc = loc;
    return v;
}

namespace {

[[noreturn]] void fail(SourceLoc loc, std::string message) { throw EvalError{loc, std::move(message)}; }

Value checked_number(double v, Dim d, SourceLoc loc) {
    if (!std::isfinite(v)) fail(loc, "the result is not a finite number");
    return Value::make_number(v, d, loc);
}

// A product or power of transforms can overflow (trans(1e15,0,0)^1000000000)
// or reach distances nothing can render: both are errors at the operator,
// as they are for trans() itself (found by fuzzing:
// fuzz/regressions/parser/transform_power_overflow_accepted).
Value checked_transform(const Transform& m, SourceLoc loc) {
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
            if (!std::isfinite(m[r][c])) fail(loc, "the result is not a finite transform");
    for (int c = 0; c < 3; ++c)
        if (std::abs(m[3][c]) > kMaxDistanceCm)
            fail(loc, fmt::format("the result moves {:g} cm, beyond the +-{:g} cm that peabody can place and render",
                                  m[3][c], kMaxDistanceCm));
    return Value::make_transform(m, loc);
}

const char* op_verb(BinaryOp op) {
    switch (op) {
        case BinaryOp::Add: return "add";
        case BinaryOp::Sub: return "subtract";
        case BinaryOp::Mul: return "multiply";
        case BinaryOp::Div: return "divide";
        case BinaryOp::Pow: return "raise";
    }
    return "?";
}

std::string op_phrase(BinaryOp op, const Value& a, const Value& b) {
    switch (op) {
        case BinaryOp::Add: return fmt::format("cannot add {} and {}", value_phrase(a), value_phrase(b));
        case BinaryOp::Sub: return fmt::format("cannot subtract {} from {}", value_phrase(b), value_phrase(a));
        case BinaryOp::Mul: return fmt::format("cannot multiply {} by {}", value_phrase(a), value_phrase(b));
        case BinaryOp::Div: return fmt::format("cannot divide {} by {}", value_phrase(a), value_phrase(b));
        case BinaryOp::Pow: return fmt::format("cannot raise {} to the power of {}", value_phrase(a), value_phrase(b));
    }
    return op_verb(op);
}

Value number_op(BinaryOp op, const Value& a, const Value& b, SourceLoc loc) {
    switch (op) {
        case BinaryOp::Add:
        case BinaryOp::Sub: {
            double x = a.number, y = b.number;
            Dim d = a.dim;
            if (a.dim != b.dim) {
                // A bare number next to a dimensioned one takes that one's
                // default unit: 90deg + 10 is 100 degrees.
                if (a.dim.bare()) {
                    x *= default_unit_factor(b.dim);
                    d = b.dim;
                } else if (b.dim.bare()) {
                    y *= default_unit_factor(a.dim);
                } else {
                    fail(loc, op_phrase(op, a, b));
                }
            }
            return checked_number(op == BinaryOp::Add ? x + y : x - y, d, loc);
        }
        case BinaryOp::Mul: return checked_number(a.number * b.number, a.dim * b.dim, loc);
        case BinaryOp::Div:
            if (b.number == 0) fail(loc, "division by zero");
            return checked_number(a.number / b.number, a.dim / b.dim, loc);
        case BinaryOp::Pow: {
            if (!b.dim.bare()) fail(loc, fmt::format("the exponent must be a number, not {}", value_phrase(b)));
            Dim d;
            if (!a.dim.bare()) {
                double n = std::round(b.number);
                if (n != b.number || std::abs(n) > 8)
                    fail(loc, fmt::format("{} can only be raised to a small whole power", value_phrase(a)));
                d = a.dim.pow(static_cast<int>(n));
            }
            if (a.number == 0 && b.number < 0) fail(loc, "division by zero (zero to a negative power)");
            return checked_number(std::pow(a.number, b.number), d, loc);
        }
    }
    fail(loc, "bad operator");
}

Value apply(BinaryOp op, const Value& a, const Value& b, SourceLoc loc) {
    using K = ValueKind;
    if (a.kind == K::Number && b.kind == K::Number) return number_op(op, a, b, loc);
    if (a.kind == K::Vector && b.kind == K::Vector && (op == BinaryOp::Add || op == BinaryOp::Sub)) {
        if (a.items.size() != b.items.size())
            fail(loc, fmt::format("cannot {} vectors of {} and {} values", op_verb(op), a.items.size(), b.items.size()));
        Value r;
        r.kind = K::Vector;
        r.loc = loc;
        for (size_t i = 0; i < a.items.size(); ++i) r.items.push_back(apply(op, a.items[i], b.items[i], loc));
        return r;
    }
    if ((op == BinaryOp::Mul || op == BinaryOp::Div) && a.kind == K::Vector && b.kind == K::Number) {
        Value r = a;
        r.loc = loc;
        for (Value& item : r.items) item = apply(op, item, b, loc);
        return r;
    }
    if (op == BinaryOp::Mul && a.kind == K::Number && b.kind == K::Vector) {
        Value r = b;
        r.loc = loc;
        for (Value& item : r.items) item = apply(op, a, item, loc);
        return r;
    }
    if (op == BinaryOp::Mul && a.kind == K::Matrix && b.kind == K::Matrix) return checked_transform(a.matrix * b.matrix, loc);
    if (op == BinaryOp::Pow && a.kind == K::Matrix && b.kind == K::Number) {
        double n = b.number;
        if (!b.dim.bare() || n != std::round(n))
            fail(loc, fmt::format("a transform can only be raised to a whole number power, not {}", format_value(b)));
        // Far past any use, and what a long holds exactly; the power is
        // still found in at most 30 squarings.
        if (std::abs(n) > 1e9)
            fail(loc, fmt::format("a transform's power must be from -1000000000 to 1000000000, not {}", n));
        Transform m;
        if (!transform_power(a.matrix, static_cast<long>(n), &m)) fail(loc, "the transform is singular: it has no inverse");
        return checked_transform(m, loc);
    }
    if (op == BinaryOp::Mul && a.kind == K::JointType && b.kind == K::JointType) {
        Value r = a;
        r.loc = loc;
        r.primitives.insert(r.primitives.end(), b.primitives.begin(), b.primitives.end());
        return r;
    }
    fail(loc, op_phrase(op, a, b));
}

Value make_reference(CastKind kind, std::vector<std::string> path, SourceLoc loc) {
    Value v;
    v.kind = ValueKind::Reference;
    v.ref.kind = kind;
    v.ref.path = std::move(path);
    v.loc = loc;
    return v;
}

}  // namespace

std::vector<std::string> split_dots(const std::string& s) {
    std::vector<std::string> parts;
    size_t start = 0;
    for (;;) {
        size_t dot = s.find('.', start);
        parts.push_back(s.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
        if (dot == std::string::npos) return parts;
        start = dot + 1;
    }
}

Value Evaluator::eval(const Expr& e, const Scope& scope) {
    switch (e.kind) {
        case ExprKind::Number: return Value::make_number(e.number, e.dim, e.loc);
        case ExprKind::String: return Value::make_string(e.text, e.loc);
        case ExprKind::Name: return eval_name(e, scope);
        case ExprKind::Paren: {
            Value v = eval(*e.items[0], scope);
            v.loc = e.loc;
            return v;
        }
        case ExprKind::Vector: {
            spend_values(e.items.size(), e.loc);
            Value v;
            v.kind = ValueKind::Vector;
            v.loc = e.loc;
            for (const ExprPtr& item : e.items) v.items.push_back(eval(*item, scope));
            return v;
        }
        case ExprKind::Negate: {
            Value v = eval(*e.items[0], scope);
            if (v.kind == ValueKind::Number) return Value::make_number(-v.number, v.dim, e.loc);
            if (v.kind == ValueKind::Vector) {
                Value minus_one = Value::make_number(-1, Dim{}, e.loc);
                return apply(BinaryOp::Mul, minus_one, v, e.loc);
            }
            fail(e.loc, fmt::format("cannot negate {}", value_phrase(v)));
        }
        case ExprKind::Binary: return eval_binary(e, scope);
        case ExprKind::Call: return eval_call(e, scope);
        case ExprKind::Cast: return eval_cast(e, scope);
    }
    fail(e.loc, "bad expression");
}

Value Evaluator::eval_binary(const Expr& e, const Scope& scope) {
    Value a = eval(*e.items[0], scope);
    Value b = eval(*e.items[1], scope);
    // Errors in the operation point at the operator; the result, when a
    // field later rejects it, points at the start of the whole expression.
    Value r = apply(e.op, a, b, e.loc);
    r.loc = a.loc;
    return r;
}

// Values inside a vector, at every depth.
static uint64_t count_values(const Value& v) {
    uint64_t n = 0;
    for (const Value& item : v.items) n += 1 + count_values(item);
    return n;
}

void Evaluator::spend_values(uint64_t n, SourceLoc at) {
    values_built_ += n;
    if (values_built_ > max_values_)
        fail(at, fmt::format("the vectors built hold more than {} values in all (the limit vector-values)",
                             max_values_));
}

Value Evaluator::eval_name(const Expr& e, const Scope& scope) {
    if (e.name.parts.size() > 1)
        fail(e.loc, fmt::format("'{}' is not a value; name a construct with a typecast such as (site){}",
                                e.name.str(), e.name.str()));
    const std::string& name = e.name.parts[0];
    if (const Value* v = scope.find(name)) {
        if (v->kind == ValueKind::Unbound) throw UnboundValue{e.loc};
        if (v->kind == ValueKind::Vector) spend_values(count_values(*v), e.loc);
        Value copy = *v;
        copy.loc = e.loc;
        return copy;
    }
    // Written as a number, these are not one: peabody's numbers are finite.
    std::string lower;
    for (char c : name) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (lower == "nan" || lower == "inf" || lower == "infinity")
        fail(e.loc, fmt::format("'{}' is not a number in peabody: numbers must be finite (and no variable '{}' has "
                                "been assigned)",
                                name, name));
    // A.2.1: using a variable before assigning it is a warning, not an error.
    sink_.warning(e.loc, fmt::format("variable '{}' is used before it is assigned a value; taken as 0", name));
    return Value::make_number(0, Dim{}, e.loc);
}

Value Evaluator::eval_cast(const Expr& e, const Scope& scope) {
    const Expr& operand = *e.items[0];
    if (operand.kind == ExprKind::Name) {
        // (site)a.b names a construct (A.3.11: the cast precedes a figure
        // name). (figure)fig with fig a variable holding a name (a motion
        // group parameter) re-casts that name. A variable holding anything
        // else cannot name a construct, so it does not hide the construct of
        // the same name: after camera = 3, (figure)camera is the figure.
        if (operand.name.parts.size() == 1) {
            if (const Value* v = scope.find(operand.name.parts[0])) {
                if (v->kind == ValueKind::Unbound) throw UnboundValue{operand.loc};
                if (v->kind == ValueKind::Reference) return make_reference(e.cast, v->ref.path, e.loc);
                if (v->kind == ValueKind::String) return make_reference(e.cast, split_dots(v->text), e.loc);
            }
        }
        return make_reference(e.cast, operand.name.parts, e.loc);
    }
    Value v = eval(operand, scope);
    if (v.kind == ValueKind::String) return make_reference(e.cast, split_dots(v.text), e.loc);
    if (v.kind == ValueKind::Reference) return make_reference(e.cast, v.ref.path, e.loc);
    fail(operand.loc, fmt::format("cannot cast {} to a {}", value_phrase(v), cast_kind_name(e.cast)));
}

Value Evaluator::eval_call(const Expr& e, const Scope& scope) {
    std::vector<Value> args;
    for (const ExprPtr& a : e.items) args.push_back(eval(*a, scope));
    // trans((x,y,z)) and trans(x,y,z) alike.
    if (args.size() == 1 && args[0].kind == ValueKind::Vector) {
        Value v = std::move(args[0]);
        args = std::move(v.items);
    }
    auto want = [&](size_t n, const char* what) {
        if (args.size() != n)
            fail(e.loc, fmt::format("{} takes {} {}, but {} {} given", e.text, n, what, args.size(),
                                    args.size() == 1 ? "was" : "were"));
    };
    if (e.text == "trans") {
        want(3, "distances");
        double d[3];
        for (int i = 0; i < 3; ++i) {
            d[i] = to_distance(args[i]);
            if (std::abs(d[i]) > kMaxDistanceCm)
                fail(args[i].loc, fmt::format("distance {:g} cm is beyond the +-{:g} cm that peabody can place and "
                                              "render",
                                              d[i], kMaxDistanceCm));
        }
        return Value::make_transform(translate(d[0], d[1], d[2]), e.loc);
    }
    if (e.text == "xyz") {
        want(3, "angles");
        return Value::make_transform(xyz(to_angle(args[0]), to_angle(args[1]), to_angle(args[2])), e.loc);
    }
    if (e.text == "R" || e.text == "T") {
        want(3, "axis components");
        int axis = -1, sign = 1, nonzero = 0;
        for (int i = 0; i < 3; ++i) {
            double c = to_scalar(args[i]);
            if (c != 0) {
                ++nonzero;
                axis = i;
                sign = c < 0 ? -1 : 1;
                if (std::abs(c) != 1) nonzero = 99;
            }
        }
        if (nonzero != 1)
            fail(e.loc, fmt::format("{} needs a coordinate axis of unit length such as (1,0,0) or (0,-1,0)", e.text));
        Value v;
        v.kind = ValueKind::JointType;
        v.loc = e.loc;
        v.primitives.push_back(JointPrimitive{e.text == "T", axis, sign});
        return v;
    }
    CastKind kind;
    if (e.text == "siteref")
        kind = CastKind::Site;
    else if (e.text == "segmentref")
        kind = CastKind::Segment;
    else if (e.text == "jointref")
        kind = CastKind::Joint;
    else
        fail(e.loc, fmt::format("unknown function '{}' (known: trans xyz R T siteref segmentref jointref)", e.text));
    want(2, "arguments (a figure and a relative name)");
    std::vector<std::string> path;
    if (args[0].kind == ValueKind::String)
        path.push_back(args[0].text);
    else if (args[0].kind == ValueKind::Reference && args[0].ref.kind == CastKind::Figure && args[0].ref.path.size() == 1)
        path.push_back(args[0].ref.path[0]);
    else
        fail(args[0].loc, fmt::format("{} needs a figure name or figure reference first, not {}", e.text,
                                      value_phrase(args[0])));
    std::vector<std::string> rel = split_dots(to_string_value(args[1], "a relative name"));
    size_t expected = kind == CastKind::Site ? 2 : 1;
    if (rel.size() != expected)
        fail(args[1].loc, fmt::format("{} needs a relative name of the form {}", e.text,
                                      kind == CastKind::Site ? "\"segment.site\"" : kind == CastKind::Segment ? "\"segment\"" : "\"joint\""));
    path.insert(path.end(), rel.begin(), rel.end());
    return make_reference(kind, std::move(path), e.loc);
}

// ---- conversions ----

static double dimensioned(const Value& v, Dim want, const char* phrase) {
    if (v.kind == ValueKind::Vector && v.items.size() == 1) return dimensioned(v.items[0], want, phrase);
    if (v.kind != ValueKind::Number) fail(v.loc, fmt::format("expected {}, found {}", phrase, value_phrase(v)));
    if (v.dim.bare()) return v.number * default_unit_factor(want);
    if (v.dim != want) fail(v.loc, fmt::format("expected {}, found {}", phrase, value_phrase(v)));
    return v.number;
}

double to_distance(const Value& v) { return dimensioned(v, Dim::distance(), "a distance"); }
double to_angle(const Value& v) { return dimensioned(v, Dim::angle_dim(), "an angle"); }
double to_time(const Value& v) { return dimensioned(v, Dim::time_dim(), "a time"); }

double to_scalar(const Value& v) {
    if (v.kind == ValueKind::Vector && v.items.size() == 1) return to_scalar(v.items[0]);
    if (v.kind != ValueKind::Number || !v.dim.bare())
        fail(v.loc, fmt::format("expected a number, found {}", value_phrase(v)));
    return v.number;
}

Transform to_transform(const Value& v) {
    if (v.kind != ValueKind::Matrix)
        fail(v.loc, fmt::format("expected a transform such as trans(x,y,z) or xyz(a,b,c), found {}", value_phrase(v)));
    return v.matrix;
}

std::string to_string_value(const Value& v, const char* what) {
    if (v.kind != ValueKind::String)
        fail(v.loc, fmt::format("expected {} in double quotes, found {}", what, value_phrase(v)));
    return v.text;
}

std::vector<Value> to_list(const Value& v) {
    if (v.kind == ValueKind::Vector) return v.items;
    return {v};
}

Imath::V3d to_triplet(const Value& v, const char* what) {
    if (v.kind != ValueKind::Vector || v.items.size() != 3)
        fail(v.loc, fmt::format("expected {} as a triplet (r, g, b), found {}", what, value_phrase(v)));
    return Imath::V3d(to_scalar(v.items[0]), to_scalar(v.items[1]), to_scalar(v.items[2]));
}

std::vector<JointPrimitive> to_joint_type(const Value& v) {
    if (v.kind != ValueKind::JointType)
        fail(v.loc, fmt::format("expected a joint type made of R(axis) and T(axis), found {}", value_phrase(v)));
    return v.primitives;
}

}  // namespace peabody
