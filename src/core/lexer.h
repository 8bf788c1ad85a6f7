// Tokens of the peabody language (.env, .fig, .post, .mgp files).
//
// Comments are `//` to the end of the line and `/* */` (docs/conventions.md
// "Lexical conventions": the reference names none). Strings are "..." or the
// typeset ''...'' pairs found in text copied from the manual. A unit suffix is
// part of the number token it follows without space (`90deg`, `1.5e-3m`).
// Comments are not tokens; they are handed back beside the tokens when asked
// for, so that a printer can keep them (docs/fmt.md).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/ast.h"
#include "core/diagnostics.h"
#include "core/units.h"

namespace peabody {

enum class TokenKind : uint8_t {
    Identifier,
    Number,
    String,
    LParen, RParen, LBrace, RBrace, LBracket, RBracket,
    Comma, Semicolon, Equals, Arrow, Dot,
    Plus, Minus, Star, Slash, Caret,
    End,
};

const char* token_kind_name(TokenKind kind);

struct Token {
    TokenKind kind = TokenKind::End;
    SourceLoc loc;
    std::string_view text;  // the token's spelling in the source
    std::string string_value;  // for String: the contents, escapes resolved
    double number = 0;         // for Number: the value in internal units
    Dim dim;                   // for Number: the unit's dimension (bare if none)
    bool has_unit = false;
    // Line breaks between the token or comment before it and this one,
    // counted up to 2 (Comment::newlines_before).
    uint8_t newlines_before = 0;
};

// Splits a whole file into tokens, ending with one End token. Lexical errors
// (an unterminated string or comment, an unknown unit, a stray character) are
// reported and the offending characters skipped, so parsing can go on.
// `comments`, when given, receives every complete comment in order.
std::vector<Token> tokenize(std::string_view text, uint32_t inclusion, DiagnosticSink& sink,
                            std::vector<Comment>* comments = nullptr);

}  // namespace peabody
