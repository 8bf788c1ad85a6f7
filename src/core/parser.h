// Recursive-descent parser: tokens -> syntax tree.
//
// Operator precedence is the reference's Figure A.3, tightest first:
// (), unary -, ^, /, *, -, +. Binary operators are left-associative except
// ^. Taken literally `-2^2` is (-2)^2 = 4 (docs/conventions.md "Expressions").
// After a syntax error the parser skips to the end of the statement and goes
// on, so one run reports every problem.
//
// Comments are attached to the statements they stand beside (ast.h, Stmt);
// the rules are in docs/fmt.md.
#pragma once

#include <string_view>

#include "core/ast.h"
#include "core/diagnostics.h"
#include "core/limits.h"

namespace peabody {

// `limits` bounds the height of each expression and the nesting of blocks, so
// that hostile input cannot exhaust the stack (here, when evaluating, or when
// freeing the tree).
ParsedFile parse_file(std::string_view text, uint32_t inclusion, DiagnosticSink& sink,
                      const InputLimits& limits = {});
// A text holding exactly one expression; null after reporting a syntax error.
ExprPtr parse_expression(std::string_view text, uint32_t inclusion, DiagnosticSink& sink,
                         const InputLimits& limits = {});

}  // namespace peabody
