#include "core/parser.h"

#include <fmt/format.h>

#include <algorithm>

#include "core/lexer.h"

namespace peabody {

namespace {

// Thrown when nesting passes a limit: the rest of the file is not parsed.
struct ParseAbort {};

bool is_block_keyword(std::string_view s, BlockKind* kind) {
    static const std::pair<std::string_view, BlockKind> kBlocks[] = {
        {"figure", BlockKind::Figure},       {"segment", BlockKind::Segment},
        {"site", BlockKind::Site},           {"joint", BlockKind::Joint},
        {"light", BlockKind::Light},         {"attribute", BlockKind::Attribute},
        {"constraint", BlockKind::Constraint}, {"motion", BlockKind::Motion},
        {"motiongroup", BlockKind::MotionGroup}, {"posture", BlockKind::Posture},
        {"postureref", BlockKind::PostureRef}, {"camera", BlockKind::Camera},
    };
    for (auto& [name, k] : kBlocks)
        if (name == s) {
            *kind = k;
            return true;
        }
    return false;
}

bool is_cast_keyword(std::string_view s, CastKind* kind) {
    static const std::pair<std::string_view, CastKind> kCasts[] = {
        {"site", CastKind::Site},     {"segment", CastKind::Segment}, {"figure", CastKind::Figure},
        {"joint", CastKind::Joint},   {"node", CastKind::Node},       {"face", CastKind::Face},
    };
    for (auto& [name, k] : kCasts)
        if (name == s) {
            *kind = k;
            return true;
        }
    return false;
}

class Parser {
public:
    Parser(std::vector<Token> tokens, std::vector<Comment> comments, DiagnosticSink& sink, const InputLimits& limits)
        : tokens_(std::move(tokens)), comments_(std::move(comments)), sink_(sink), limits_(limits) {}

    // One expression filling the whole text (command-line values).
    ExprPtr run_expression() {
        try {
            ExprPtr e = expression();
            if (!at(TokenKind::End)) fail(fmt::format("unexpected {} after the expression", describe(cur())));
            return e;
        } catch (const SyntaxError&) {
        } catch (const ParseAbort&) {
        }
        return nullptr;
    }

    ParsedFile run() {
        ParsedFile file;
        try {
            while (!at(TokenKind::End)) {
                if (at(TokenKind::RBrace)) {
                    error(cur().loc, "unmatched '}'");
                    advance();
                    continue;
                }
                if (StmtPtr s = statement()) file.statements.push_back(std::move(s));
            }
            file.comments_end = comments_before(UINT32_MAX);
        } catch (const ParseAbort&) {
        }
        return file;
    }

private:
    // Thrown inside a statement on a syntax error; caught by statement().
    struct SyntaxError {};

    const Token& cur() const { return tokens_[pos_]; }
    const Token& ahead(size_t n) const { return tokens_[std::min(pos_ + n, tokens_.size() - 1)]; }
    bool at(TokenKind k) const { return cur().kind == k; }
    bool at_word(std::string_view w) const { return at(TokenKind::Identifier) && cur().text == w; }
    const Token& advance() {
        const Token& t = tokens_[pos_];
        if (pos_ + 1 < tokens_.size()) ++pos_;
        return t;
    }
    void error(SourceLoc loc, std::string message) { sink_.error(loc, std::move(message)); }

    std::string describe(const Token& t) const {
        if (t.kind == TokenKind::End) return "end of file";
        if (t.kind == TokenKind::String) return fmt::format("string \"{}\"", t.string_value);
        return fmt::format("'{}'", t.text);
    }

    // At the end of the file, point just after the last token: the line a
    // user must fix, not an empty one below it.
    SourceLoc here() const {
        if (!at(TokenKind::End) || pos_ == 0) return cur().loc;
        const Token& last = tokens_[pos_ - 1];
        return SourceLoc{last.loc.inclusion, static_cast<uint32_t>(last.loc.offset + last.text.size())};
    }

    [[noreturn]] void fail(std::string message) {
        error(here(), std::move(message));
        throw SyntaxError{};
    }

    const Token& expect(TokenKind k, std::string_view context) {
        if (!at(k)) fail(fmt::format("expected {} {}, found {}", token_kind_name(k), context, describe(cur())));
        return advance();
    }

    // Skips to just after the next ';' at this nesting level, or to a '}' that
    // closes the enclosing block (left for the caller), skipping nested blocks.
    void synchronize() {
        int depth = 0;
        while (!at(TokenKind::End)) {
            if (at(TokenKind::LBrace)) ++depth;
            if (at(TokenKind::RBrace)) {
                if (depth == 0) return;
                --depth;
                advance();
                if (depth == 0) return;
                continue;
            }
            if (at(TokenKind::Semicolon) && depth == 0) {
                advance();
                return;
            }
            advance();
        }
    }

    // ---- comments (docs/fmt.md) ----

    // The comments not yet attached that start before `offset`.
    std::vector<Comment> comments_before(uint32_t offset) {
        std::vector<Comment> out;
        while (next_comment_ < comments_.size() && comments_[next_comment_].loc.offset < offset)
            out.push_back(std::move(comments_[next_comment_++]));
        return out;
    }
    // The comments on the line of the token just consumed, after it.
    std::vector<Comment> comments_on_this_line() {
        std::vector<Comment> out;
        while (next_comment_ < comments_.size() && comments_[next_comment_].newlines_before == 0 &&
               comments_[next_comment_].loc.offset < cur().loc.offset)
            out.push_back(std::move(comments_[next_comment_++]));
        return out;
    }
    // Comments moved from inside a statement to above it: the line breaks
    // around them no longer mean anything.
    static void append_moved(std::vector<Comment>& to, std::vector<Comment> more) {
        for (Comment& c : more) {
            c.newlines_before = 1;
            to.push_back(std::move(c));
        }
    }
    // Where the token consumed last ends.
    uint32_t consumed_end() const {
        if (pos_ == 0) return 0;
        const Token& t = tokens_[pos_ - 1];
        return t.loc.offset + static_cast<uint32_t>(t.text.size());
    }

    StmtPtr statement() {
        size_t start = pos_;
        if (at(TokenKind::Semicolon)) {  // an empty statement; comments before it go to the next one
            advance();
            return nullptr;
        }
        try {
            const bool blank_line = cur().newlines_before >= 2;
            std::vector<Comment> before = comments_before(cur().loc.offset);
            StmtPtr s = statement_inner();
            s->blank_line_before = blank_line;
            // Comments inside the statement (between the words of a header,
            // among the items of a value) go above it, after those written there.
            append_moved(s->comments_before, comments_before(consumed_end()));
            // A blank line above a statement stays above its comments.
            if (before.empty() && !s->comments_before.empty() && blank_line) {
                s->comments_before.front().newlines_before = 2;
                s->blank_line_before = false;
            }
            before.insert(before.end(), std::make_move_iterator(s->comments_before.begin()),
                          std::make_move_iterator(s->comments_before.end()));
            s->comments_before = std::move(before);
            s->comments_after = comments_on_this_line();
            return s;
        } catch (const SyntaxError&) {
            if (pos_ == start) advance();  // always make progress
            synchronize();
            return nullptr;
        }
    }

    StmtPtr statement_inner() {
        if (!at(TokenKind::Identifier)) fail(fmt::format("expected a statement, found {}", describe(cur())));
        auto s = std::make_unique<Stmt>();
        s->loc = cur().loc;
        if (ahead(1).kind == TokenKind::Equals) {
            s->kind = StmtKind::Assign;
            s->field = std::string(cur().text);
            s->field_loc = cur().loc;
            advance();
            advance();
            s->value = expression();
            // `attributes = a, b;` is accepted without parentheses
            // (docs/conventions.md "Names and fields").
            while (s->field == "attributes" && at(TokenKind::Comma)) {
                advance();
                s->values.push_back(expression());
            }
            expect(TokenKind::Semicolon, "after the assignment");
            return s;
        }
        if (at_word("include")) {
            s->kind = StmtKind::Include;
            advance();
            const Token& f = expect(TokenKind::String, "(the file name) after 'include'");
            s->file = f.string_value;
            s->file_loc = f.loc;
            expect(TokenKind::Semicolon, "after the include statement");
            return s;
        }
        if (at_word("connect")) {
            s->kind = StmtKind::Connect;
            advance();
            connect_sites(*s);
            return s;
        }
        BlockKind kind;
        if (!is_block_keyword(cur().text, &kind)) {
            if (ahead(1).kind == TokenKind::Identifier || ahead(1).kind == TokenKind::Arrow ||
                ahead(1).kind == TokenKind::LBrace)
                fail(fmt::format("unknown construct '{}' (known: figure segment site joint light attribute "
                                 "constraint motion motiongroup posture postureref camera)",
                                 cur().text));
            fail(fmt::format("expected a statement, found {}", describe(cur())));
        }
        s->block = kind;
        advance();
        if (at(TokenKind::LBracket)) return instantiation(std::move(s));
        if (at(TokenKind::LParen) || at(TokenKind::LBrace)) return file_header(std::move(s));
        s->name = qualified_name(fmt::format("(the {} name)", block_kind_name(kind)));
        // `motion arm4 arm1 {` (A.3.11): a motion's name may be several words.
        while (kind == BlockKind::Motion && s->name.parts.size() == 1 && at(TokenKind::Identifier)) {
            s->name.parts[0] += " ";
            s->name.parts[0] += advance().text;
        }
        if (at(TokenKind::Arrow)) {
            advance();
            s->kind = StmtKind::Arrow;
            const Token& f = expect(TokenKind::Identifier, "(a field name) after '->'");
            s->field = std::string(f.text);
            s->field_loc = f.loc;
            if (s->field == "connect") return connect_after_arrow(std::move(s));
            expect(TokenKind::Equals, fmt::format("after '{}'", s->field));
            s->value = expression();
            expect(TokenKind::Semicolon, "after the assignment");
            return s;
        }
        s->kind = StmtKind::Block;
        if (at(TokenKind::Semicolon)) {
            advance();
            return s;
        }
        if (!at(TokenKind::LBrace))
            fail(fmt::format("expected '{{', '->' or ';' after {} {}, found {}", block_kind_name(kind), s->name.str(),
                             describe(cur())));
        block_body(*s);
        return s;
    }

    // `A to B;` after the word connect.
    void connect_sites(Stmt& s) {
        s.connect_from = qualified_name("the first site after 'connect'");
        if (!at_word("to")) fail(fmt::format("expected 'to' between the two sites of 'connect', found {}", describe(cur())));
        advance();
        s.connect_to = qualified_name("the second site after 'to'");
        expect(TokenKind::Semicolon, "after the connect statement");
    }

    // The text of a dotted name starting at token `i`, advancing `i` past it;
    // empty if no name starts there. Reads ahead without consuming.
    std::string name_ahead(size_t& i) const {
        auto tok = [&](size_t k) -> const Token& { return ahead(k - pos_); };
        if (tok(i).kind != TokenKind::Identifier) return {};
        std::string name(tok(i++).text);
        while (tok(i).kind == TokenKind::Dot && tok(i + 1).kind == TokenKind::Identifier) {
            name += ".";
            name += tok(i + 1).text;
            i += 2;
        }
        return name;
    }

    // `joint j->connect a.p to b.q;`: connect is a statement of a joint block
    // (A.3.5), not a field, so no arrow can set it. Reported at the word, with
    // the block to write in the user's own names. When a whole connect
    // statement follows, the joint is still read as that block, so that its
    // figure is not also reported as falling apart.
    StmtPtr connect_after_arrow(StmtPtr s) {
        size_t i = pos_;
        std::string from = name_ahead(i), to;
        if (!from.empty() && ahead(i - pos_).kind == TokenKind::Identifier && ahead(i - pos_).text == "to")
            to = name_ahead(++i);
        const bool whole = !to.empty() && ahead(i - pos_).kind == TokenKind::Semicolon;
        if (s->block != BlockKind::Joint) {
            error(s->field_loc, fmt::format("'connect' is a statement of a joint block, not a field of a {}",
                                            block_kind_name(s->block)));
            throw SyntaxError{};
        }
        error(s->field_loc, fmt::format("'connect' is a statement, not a field, so it cannot follow '->'; write the "
                                        "joint as a block: joint {} {{ connect {}; }}",
                                        s->name.str(), whole ? from + " to " + to : "SEGMENT.SITE to SEGMENT.SITE"));
        if (!whole) throw SyntaxError{};
        auto connect = std::make_unique<Stmt>();
        connect->kind = StmtKind::Connect;
        connect->loc = s->field_loc;
        connect_sites(*connect);
        s->kind = StmtKind::Block;
        s->field.clear();
        s->has_body = true;
        s->body.push_back(std::move(connect));
        return s;
    }

    void block_body(Stmt& s) {
        SourceLoc open = cur().loc;
        append_moved(s.comments_before, comments_before(open.offset));  // inside the header
        advance();  // '{'
        if (++block_depth_ > limits_.block_depth) {
            error(open, fmt::format("blocks nested more than {} deep (the limit block-depth)", limits_.block_depth));
            throw ParseAbort{};
        }
        s.has_body = true;
        s.comments_open = comments_on_this_line();
        while (!at(TokenKind::RBrace)) {
            if (at(TokenKind::End)) {
                error(open, "this '{' has no matching '}'");
                --block_depth_;
                return;
            }
            if (StmtPtr inner = statement()) s.body.push_back(std::move(inner));
        }
        s.comments_close = comments_before(cur().loc.offset);
        advance();  // '}'
        --block_depth_;
        if (at(TokenKind::Semicolon)) advance();  // a ';' after '}' is harmless
    }

    StmtPtr instantiation(StmtPtr s) {
        if (s->block != BlockKind::Figure && s->block != BlockKind::Posture && s->block != BlockKind::PostureRef &&
            s->block != BlockKind::MotionGroup)
            fail(fmt::format("a {} cannot be read from a file; only figure, posture, postureref and motiongroup can",
                             block_kind_name(s->block)));
        s->kind = StmtKind::Instantiate;
        advance();  // '['
        const Token& f = expect(TokenKind::String, "(the file name in double quotes) after '['");
        s->file = f.string_value;
        s->file_loc = f.loc;
        expect(TokenKind::RBracket, "after the file name");
        if (at(TokenKind::LParen)) s->args = argument_list();
        s->name = qualified_name(fmt::format("(the name of the {})", block_kind_name(s->block)));
        if (at(TokenKind::LBrace)) {
            block_body(*s);
            return s;
        }
        expect(TokenKind::Semicolon, fmt::format("after {} {}", block_kind_name(s->block), s->name.str()));
        return s;
    }

    StmtPtr file_header(StmtPtr s) {
        s->kind = StmtKind::FileHeader;
        if (at(TokenKind::LParen)) {
            advance();
            while (!at(TokenKind::RParen)) {
                const Token& p = expect(TokenKind::Identifier, "(a parameter name)");
                s->params.emplace_back(p.text);
                s->param_locs.push_back(p.loc);
                if (!at(TokenKind::Comma)) break;
                advance();
            }
            expect(TokenKind::RParen, "after the parameters");
        }
        if (!at(TokenKind::LBrace)) fail(fmt::format("expected '{{' to open the {} body, found {}", block_kind_name(s->block), describe(cur())));
        block_body(*s);
        return s;
    }

    QualifiedName qualified_name(std::string_view what) {
        QualifiedName n;
        const Token& first = expect(TokenKind::Identifier, what);
        n.parts.emplace_back(first.text);
        n.locs.push_back(first.loc);
        while (at(TokenKind::Dot)) {
            advance();
            const Token& part = expect(TokenKind::Identifier, "after '.'");
            n.parts.emplace_back(part.text);
            n.locs.push_back(part.loc);
        }
        return n;
    }

    std::vector<ExprPtr> argument_list() {
        std::vector<ExprPtr> args;
        expect(TokenKind::LParen, "");
        if (at(TokenKind::RParen)) {
            advance();
            return args;
        }
        for (;;) {
            args.push_back(expression());
            if (at(TokenKind::Comma)) {
                advance();
                continue;
            }
            expect(TokenKind::RParen, "or ',' in the argument list");
            return args;
        }
    }

    // ---- expressions, loosest first: +, -, *, /, ^, unary -, primary ----

    // Two guards share the one limit. DepthGuard bounds the recursion while
    // parsing (parentheses, unary minus, casts, right-nested ^); finish()
    // bounds the finished tree's height, which also grows along flat chains
    // such as 1+1+...+1 that parse in a loop but evaluate recursively.
    [[noreturn]] void too_deep(SourceLoc at) {
        error(at, fmt::format("expression nested more than {} levels deep (the limit expression-depth)",
                              limits_.expression_depth));
        throw ParseAbort{};
    }
    struct DepthGuard {
        Parser& p;
        explicit DepthGuard(Parser& parser) : p(parser) {
            if (++p.expr_depth_ > p.limits_.expression_depth) {
                --p.expr_depth_;
                p.too_deep(p.cur().loc);
            }
        }
        ~DepthGuard() { --p.expr_depth_; }
    };
    ExprPtr finish(ExprPtr e) {
        int below = 0;
        for (const ExprPtr& item : e->items) below = std::max(below, item->height);
        e->height = below + 1;
        if (e->height > limits_.expression_depth) too_deep(e->loc);
        return e;
    }

    ExprPtr binary(BinaryOp op, SourceLoc loc, ExprPtr lhs, ExprPtr rhs) {
        auto e = std::make_unique<Expr>();
        e->kind = ExprKind::Binary;
        e->op = op;
        e->loc = loc;
        e->items.push_back(std::move(lhs));
        e->items.push_back(std::move(rhs));
        return finish(std::move(e));
    }

    ExprPtr expression() {
        DepthGuard guard(*this);
        ExprPtr lhs = subtraction();
        while (at(TokenKind::Plus)) {
            SourceLoc loc = advance().loc;
            lhs = binary(BinaryOp::Add, loc, std::move(lhs), subtraction());
        }
        return lhs;
    }
    ExprPtr subtraction() {
        ExprPtr lhs = multiplication();
        while (at(TokenKind::Minus)) {
            SourceLoc loc = advance().loc;
            lhs = binary(BinaryOp::Sub, loc, std::move(lhs), multiplication());
        }
        return lhs;
    }
    ExprPtr multiplication() {
        ExprPtr lhs = division();
        while (at(TokenKind::Star)) {
            SourceLoc loc = advance().loc;
            lhs = binary(BinaryOp::Mul, loc, std::move(lhs), division());
        }
        return lhs;
    }
    ExprPtr division() {
        ExprPtr lhs = power();
        while (at(TokenKind::Slash)) {
            SourceLoc loc = advance().loc;
            lhs = binary(BinaryOp::Div, loc, std::move(lhs), power());
        }
        return lhs;
    }
    // Each level of nesting (a parenthesis, a unary minus, a right-nested ^)
    // passes one DepthGuard, so the limit counts levels as a user sees them.
    ExprPtr power() {
        ExprPtr base = unary();
        if (at(TokenKind::Caret)) {
            SourceLoc loc = advance().loc;
            DepthGuard guard(*this);
            return binary(BinaryOp::Pow, loc, std::move(base), power());
        }
        return base;
    }
    ExprPtr unary() {
        if (at(TokenKind::Minus)) {
            DepthGuard guard(*this);
            auto e = std::make_unique<Expr>();
            e->kind = ExprKind::Negate;
            e->loc = advance().loc;
            e->items.push_back(unary());
            return finish(std::move(e));
        }
        return primary();
    }

    ExprPtr primary() {
        auto e = std::make_unique<Expr>();
        e->loc = cur().loc;
        switch (cur().kind) {
            case TokenKind::Number: {
                const Token& t = advance();
                // `10 cm`: the unit must touch its number (docs/conventions.md
                // "Lexical conventions").
                if (!t.has_unit && at(TokenKind::Identifier) && find_unit(cur().text))
                    fail(fmt::format("a unit follows its number without a space: write {}{}", t.text, cur().text));
                e->kind = ExprKind::Number;
                e->spelling = std::string(t.text);
                e->number = t.number;
                e->dim = t.dim;
                e->has_unit = t.has_unit;
                return e;
            }
            case TokenKind::String:
                e->kind = ExprKind::String;
                e->text = advance().string_value;
                return e;
            case TokenKind::Identifier: {
                if (ahead(1).kind == TokenKind::LParen) {
                    e->kind = ExprKind::Call;
                    e->text = std::string(advance().text);
                    e->items = argument_list();
                    return finish(std::move(e));
                }
                e->kind = ExprKind::Name;
                e->name = qualified_name("");
                return e;
            }
            case TokenKind::LParen: {
                CastKind cast;
                if (ahead(1).kind == TokenKind::Identifier && is_cast_keyword(ahead(1).text, &cast) &&
                    ahead(2).kind == TokenKind::RParen) {
                    advance();
                    advance();
                    advance();
                    e->kind = ExprKind::Cast;
                    e->cast = cast;
                    DepthGuard guard(*this);
                    e->items.push_back(unary());
                    return finish(std::move(e));
                }
                advance();
                if (at(TokenKind::RParen)) {  // () is the empty vector
                    advance();
                    e->kind = ExprKind::Vector;
                    return e;
                }
                e->items.push_back(expression());
                bool comma = false;
                while (at(TokenKind::Comma)) {
                    comma = true;
                    advance();
                    e->items.push_back(expression());
                }
                expect(TokenKind::RParen, comma ? "or ',' in the vector" : "to close '('");
                e->kind = comma ? ExprKind::Vector : ExprKind::Paren;
                return finish(std::move(e));
            }
            default:
                fail(fmt::format("expected a value, found {}", describe(cur())));
        }
    }

    std::vector<Token> tokens_;
    std::vector<Comment> comments_;
    size_t next_comment_ = 0;  // comments_[next_comment_...] are not attached yet
    DiagnosticSink& sink_;
    size_t pos_ = 0;
    const InputLimits& limits_;
    int expr_depth_ = 0;
    int block_depth_ = 0;
};

}  // namespace

ParsedFile parse_file(std::string_view text, uint32_t inclusion, DiagnosticSink& sink, const InputLimits& limits) {
    std::vector<Comment> comments;
    std::vector<Token> tokens = tokenize(text, inclusion, sink, &comments);
    return Parser(std::move(tokens), std::move(comments), sink, limits).run();
}

ExprPtr parse_expression(std::string_view text, uint32_t inclusion, DiagnosticSink& sink, const InputLimits& limits) {
    return Parser(tokenize(text, inclusion, sink), {}, sink, limits).run_expression();
}

}  // namespace peabody
