// Expression evaluation and conversion of values to what a field expects.
//
// Errors are thrown as EvalError and caught by the loader at the statement,
// which reports them and goes on with the next statement.
#pragma once

#include <string>
#include <unordered_map>
#include <vector>

#include "core/ast.h"
#include "core/diagnostics.h"
#include "core/limits.h"
#include "core/value.h"

namespace peabody {

struct EvalError {
    SourceLoc loc;
    std::string message;
};

// Thrown when an expression uses a parameter that has no value: a figure,
// posture or motion group file checked on its own (LoadOptions::
// file_on_its_own). Its value cannot be known, so the statement is left
// unchecked, without a diagnostic: it is not an error in the file.
struct UnboundValue {
    SourceLoc loc;
};

// The value of a parameter given none.
Value unbound_value(SourceLoc loc);

// Variables (A.2.1): `name = expr;` anywhere. A figure, posture or motion
// group file gets its own scope holding its parameters, inside the scope of
// the file that instantiated it.
struct Scope {
    std::unordered_map<std::string, Value> variables;
    Scope* parent = nullptr;

    // Looks the name up here, then in the enclosing scopes.
    const Value* find(const std::string& name) const;
    // Assigns here: a figure file's variables never change the variables of
    // the file that instantiated it.
    void assign(const std::string& name, Value v);
};

class Evaluator {
public:
    // `max_values` bounds the values vectors hold, summed over everything
    // this evaluator builds (InputLimits::vector_values): a vector variable
    // copied into a vector of ten, nine times over, is 10^9 values from a few
    // lines of text.
    explicit Evaluator(DiagnosticSink& sink, uint64_t max_values = InputLimits{}.vector_values)
        : sink_(sink), max_values_(max_values) {}
    Value eval(const Expr& e, const Scope& scope);

private:
    Value eval_name(const Expr& e, const Scope& scope);
    Value eval_call(const Expr& e, const Scope& scope);
    Value eval_cast(const Expr& e, const Scope& scope);
    Value eval_binary(const Expr& e, const Scope& scope);
    void spend_values(uint64_t n, SourceLoc at);
    DiagnosticSink& sink_;
    uint64_t max_values_;
    uint64_t values_built_ = 0;
};

// "a.b.c" -> {"a", "b", "c"}: names given as strings ("seg.site").
std::vector<std::string> split_dots(const std::string& s);

// Conversions. A bare number takes the default unit of the place (cm, deg, sec).
double to_distance(const Value& v);
double to_angle(const Value& v);
double to_time(const Value& v);
double to_scalar(const Value& v);  // a dimensionless number
Transform to_transform(const Value& v);
std::string to_string_value(const Value& v, const char* what);
// A vector of values; a single non-vector value is a vector of one
// (docs/conventions.md "Names and fields").
std::vector<Value> to_list(const Value& v);
// A triplet of dimensionless numbers (colours).
Imath::V3d to_triplet(const Value& v, const char* what);
// A joint type: a product of R/T primitives.
std::vector<JointPrimitive> to_joint_type(const Value& v);

}  // namespace peabody
