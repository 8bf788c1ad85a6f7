#include "core/lexer.h"

#include <cmath>

#include <fast_float/fast_float.h>
#include <fmt/format.h>

namespace peabody {

const char* token_kind_name(TokenKind kind) {
    switch (kind) {
        case TokenKind::Identifier: return "a name";
        case TokenKind::Number: return "a number";
        case TokenKind::String: return "a string";
        case TokenKind::LParen: return "'('";
        case TokenKind::RParen: return "')'";
        case TokenKind::LBrace: return "'{'";
        case TokenKind::RBrace: return "'}'";
        case TokenKind::LBracket: return "'['";
        case TokenKind::RBracket: return "']'";
        case TokenKind::Comma: return "','";
        case TokenKind::Semicolon: return "';'";
        case TokenKind::Equals: return "'='";
        case TokenKind::Arrow: return "'->'";
        case TokenKind::Dot: return "'.'";
        case TokenKind::Plus: return "'+'";
        case TokenKind::Minus: return "'-'";
        case TokenKind::Star: return "'*'";
        case TokenKind::Slash: return "'/'";
        case TokenKind::Caret: return "'^'";
        case TokenKind::End: return "end of file";
    }
    return "?";
}

namespace {

bool is_ident_start(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }
bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool is_ident_char(char c) { return is_ident_start(c) || is_digit(c); }

class Lexer {
public:
    Lexer(std::string_view text, uint32_t inclusion, DiagnosticSink& sink, std::vector<Comment>* comments)
        : text_(text), inclusion_(inclusion), sink_(sink), comments_(comments) {}

    std::vector<Token> run() {
        std::vector<Token> tokens;
        // A UTF-8 byte order mark, as some editors write, is not text.
        if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;
        for (;;) {
            skip_space_and_comments();
            Token t;
            t.loc = loc(pos_);
            t.newlines_before = newlines_;
            newlines_ = 0;
            if (pos_ >= text_.size()) {
                t.kind = TokenKind::End;
                tokens.push_back(std::move(t));
                return tokens;
            }
            if (lex_one(t)) tokens.push_back(std::move(t));
        }
    }

private:
    SourceLoc loc(size_t offset) const { return SourceLoc{inclusion_, static_cast<uint32_t>(offset)}; }
    char peek(size_t ahead = 0) const { return pos_ + ahead < text_.size() ? text_[pos_ + ahead] : '\0'; }

    void skip_space_and_comments() {
        while (pos_ < text_.size()) {
            char c = text_[pos_];
            if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v') {
                if (c == '\n' && newlines_ < 2) ++newlines_;
                ++pos_;
            } else if (c == '/' && peek(1) == '/') {
                size_t start = pos_;
                while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
                // A CR of a CRLF line end, or spaces before it, are not the comment's text.
                size_t end = pos_;
                while (end > start && (text_[end - 1] == '\r' || text_[end - 1] == ' ' || text_[end - 1] == '\t')) --end;
                keep_comment(start, end);
            } else if (c == '/' && peek(1) == '*') {
                size_t start = pos_;
                size_t end = text_.find("*/", pos_ + 2);
                if (end == std::string_view::npos) {
                    sink_.error(loc(start), "unterminated comment: '/*' has no matching '*/'");
                    pos_ = text_.size();
                } else {
                    pos_ = end + 2;
                    keep_comment(start, pos_);
                }
            } else {
                return;
            }
        }
    }

    void keep_comment(size_t start, size_t end) {
        if (comments_)
            comments_->push_back(Comment{loc(start), std::string(text_.substr(start, end - start)), newlines_});
        newlines_ = 0;
    }

    // Lexes one token into t; returns false when the characters were an error
    // that produced no token.
    bool lex_one(Token& t) {
        size_t start = pos_;
        char c = text_[pos_];
        auto single = [&](TokenKind k) {
            t.kind = k;
            ++pos_;
            t.text = text_.substr(start, 1);
            return true;
        };
        if (is_ident_start(c)) {
            while (pos_ < text_.size() && is_ident_char(text_[pos_])) ++pos_;
            t.kind = TokenKind::Identifier;
            t.text = text_.substr(start, pos_ - start);
            return true;
        }
        if (is_digit(c) || (c == '.' && is_digit(peek(1)))) return lex_number(t);
        if (c == '"') return lex_string(t, '"', 1);
        if (c == '\'' && peek(1) == '\'') return lex_string(t, '\'', 2);
        switch (c) {
            case '(': return single(TokenKind::LParen);
            case ')': return single(TokenKind::RParen);
            case '{': return single(TokenKind::LBrace);
            case '}': return single(TokenKind::RBrace);
            case '[': return single(TokenKind::LBracket);
            case ']': return single(TokenKind::RBracket);
            case ',': return single(TokenKind::Comma);
            case ';': return single(TokenKind::Semicolon);
            case '=': return single(TokenKind::Equals);
            case '.': return single(TokenKind::Dot);
            case '+': return single(TokenKind::Plus);
            case '*': return single(TokenKind::Star);
            case '/': return single(TokenKind::Slash);
            case '^': return single(TokenKind::Caret);
            case '-':
                if (peek(1) == '>') {
                    t.kind = TokenKind::Arrow;
                    pos_ += 2;
                    t.text = text_.substr(start, 2);
                    return true;
                }
                return single(TokenKind::Minus);
            default: break;
        }
        // Report a run of unexpected bytes once, not byte by byte; the
        // first is always consumed (a lone ' is a token start but no token).
        ++pos_;
        while (pos_ < text_.size() && !is_expected_start(text_[pos_])) ++pos_;
        unsigned char uc = static_cast<unsigned char>(c);
        if (uc >= 0x20 && uc < 0x7f)
            sink_.error(loc(start), fmt::format("unexpected character '{}'", c));
        else
            sink_.error(loc(start), fmt::format("unexpected byte 0x{:02x}", uc));
        return false;
    }

    static bool is_expected_start(char c) {
        return is_ident_char(c) || c == ' ' || c == '\t' || c == '\n' || c == '\r' ||
               std::string_view("(){}[],;=.+-*/^\"'").find(c) != std::string_view::npos;
    }

    bool lex_number(Token& t) {
        size_t start = pos_;
        while (is_digit(peek())) ++pos_;
        if (peek() == '.') {
            ++pos_;
            while (is_digit(peek())) ++pos_;
        }
        // Exponent (an extension, docs/conventions.md "Lexical conventions"):
        // only when digits follow, so that a unit starting with 'e' would still
        // be read as a unit.
        if ((peek() == 'e' || peek() == 'E') &&
            (is_digit(peek(1)) || ((peek(1) == '+' || peek(1) == '-') && is_digit(peek(2))))) {
            pos_ += 2;
            while (is_digit(peek())) ++pos_;
        }
        double value = 0;
        auto result = fast_float::from_chars(text_.data() + start, text_.data() + pos_, value);
        t.kind = TokenKind::Number;
        if (result.ec != std::errc() || !std::isfinite(value)) {
            sink_.error(loc(start), fmt::format("number '{}' is out of range", text_.substr(start, pos_ - start)));
            value = 0;
        }
        if (is_ident_start(peek())) {
            size_t unit_start = pos_;
            while (is_ident_char(peek())) ++pos_;
            std::string_view name = text_.substr(unit_start, pos_ - unit_start);
            if (auto unit = find_unit(name)) {
                value *= unit->to_internal;
                t.dim = unit->dim;
                t.has_unit = true;
            } else {
                sink_.error(loc(unit_start),
                            fmt::format("unknown unit '{}' after {} (known: mm cm m in ft yd deg rad sec s ms; a name "
                                        "cannot start with a digit)",
                                        name, text_.substr(start, unit_start - start)));
            }
        }
        t.number = value;
        t.text = text_.substr(start, pos_ - start);
        return true;
    }

    bool lex_string(Token& t, char quote, size_t quote_len) {
        size_t start = pos_;
        pos_ += quote_len;
        std::string value;
        for (;;) {
            if (pos_ >= text_.size() || text_[pos_] == '\n') {
                sink_.error(loc(start), "unterminated string");
                break;
            }
            char c = text_[pos_];
            if (quote_len == 1 && c == '"') {
                ++pos_;
                break;
            }
            if (quote_len == 2 && c == '\'' && peek(1) == '\'') {
                pos_ += 2;
                break;
            }
            if (c == '\\' && quote == '"' && (peek(1) == '"' || peek(1) == '\\')) {
                value += peek(1);
                pos_ += 2;
                continue;
            }
            value += c;
            ++pos_;
        }
        t.kind = TokenKind::String;
        t.string_value = std::move(value);
        t.text = text_.substr(start, pos_ - start);
        return true;
    }

    std::string_view text_;
    uint32_t inclusion_;
    DiagnosticSink& sink_;
    std::vector<Comment>* comments_;
    size_t pos_ = 0;
    uint8_t newlines_ = 0;  // line breaks since the last token or comment, up to 2
};

}  // namespace

std::vector<Token> tokenize(std::string_view text, uint32_t inclusion, DiagnosticSink& sink,
                            std::vector<Comment>* comments) {
    return Lexer(text, inclusion, sink, comments).run();
}

}  // namespace peabody
