// The canonical printer of peabody syntax trees: `peabody fmt`, and the writer
// `peabody posture` uses (docs/fmt.md).
//
// Prints every statement and expression of ast.h as text that parses back to
// the same tree: numbers as they were spelt (Expr::spelling), strings in
// double quotes with `"` and `\` escaped, parentheses exactly where the tree
// has a Paren, and the comments where the parser attached them. The layout is
// fixed, so printing the tree of printed text gives that text again:
//
//   - 4 spaces per block level, one statement per line, LF line ends, and a
//     final newline;
//   - one blank line where the source had one or more between two
//     statements or comments of a block, none at the start of a block or of
//     the file;
//   - `a + b`, `a - b`, `a * b`, `a / b` with spaces, `a^b` without;
//     `(x, y, z)`, `f(a, b)`, `(site)name`, `-x`, `kind name->field = v;`;
//   - a statement whose value is a vector or a call and would pass 100
//     columns is filled: as many items per line as fit, the rest on lines
//     indented one level more;
//   - comments above a statement on lines of their own, comments at the end of
//     its line two spaces after it.
#pragma once

#include <string>

#include "core/ast.h"

namespace peabody {

inline constexpr size_t kPrintWidth = 100;

std::string print_file(const ParsedFile& file);

// One expression on one line, as it would stand in a statement.
std::string print_expression(const Expr& e);

// A string literal: "..." with `"` and `\` escaped (lexer.h reads them back).
std::string quote_string(const std::string& text);

}  // namespace peabody
