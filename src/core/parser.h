// Recursive-descent parser: tokens -> syntax tree.
//
// Operator precedence is the reference's Figure A.3, tightest first:
// (), unary -, ^, /, *, -, +. Binary operators are left-associative except
// ^. Taken literally `-2^2` is (-2)^2 = 4 (NOTES.md). After a syntax error the
// parser skips to the end of the statement and goes on, so one run reports
// every problem.
#pragma once

#include <string_view>

#include "core/ast.h"
#include "core/diagnostics.h"

namespace peabody {

// Limits that keep hostile input from exhausting the stack.
inline constexpr int kMaxExpressionDepth = 200;
inline constexpr int kMaxBlockDepth = 64;

ParsedFile parse_file(std::string_view text, uint32_t inclusion, DiagnosticSink& sink);
// A text holding exactly one expression; null after reporting a syntax error.
ExprPtr parse_expression(std::string_view text, uint32_t inclusion, DiagnosticSink& sink);

}  // namespace peabody
