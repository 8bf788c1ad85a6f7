#include "core/printer.h"

#include <fmt/format.h>

namespace peabody {

namespace {

constexpr size_t kIndent = 4;

const char* op_text(BinaryOp op) {
    switch (op) {
        case BinaryOp::Add: return " + ";
        case BinaryOp::Sub: return " - ";
        case BinaryOp::Mul: return " * ";
        case BinaryOp::Div: return " / ";
        case BinaryOp::Pow: return "^";
    }
    return " ? ";
}

// A number of a tree built by code without a spelling: its value in the
// internal units, which read back to the same value.
std::string unspelt_number(const Expr& e) {
    std::string s = fmt::format("{}", e.number);
    if (!e.has_unit) return s;
    if (e.dim == Dim::distance()) return s + "cm";
    if (e.dim == Dim::angle_dim()) return s + "rad";
    if (e.dim == Dim::time_dim()) return s + "sec";
    return s;
}

void print_expr(std::string& out, const Expr& e) {
    auto list = [&](const std::vector<ExprPtr>& items) {
        for (size_t i = 0; i < items.size(); ++i) {
            if (i) out += ", ";
            print_expr(out, *items[i]);
        }
    };
    switch (e.kind) {
        case ExprKind::Number: out += e.spelling.empty() ? unspelt_number(e) : e.spelling; return;
        case ExprKind::String: out += quote_string(e.text); return;
        case ExprKind::Name: out += e.name.str(); return;
        case ExprKind::Vector:
            // A vector of one item prints as a Paren; no parsed tree has one.
            out += '(';
            list(e.items);
            out += ')';
            return;
        case ExprKind::Paren:
            out += '(';
            print_expr(out, *e.items[0]);
            out += ')';
            return;
        case ExprKind::Negate:
            out += '-';
            print_expr(out, *e.items[0]);
            return;
        case ExprKind::Binary:
            // The parser built the tree by precedence, with a Paren wherever
            // the text had one, so no parenthesis is needed beyond those.
            print_expr(out, *e.items[0]);
            out += op_text(e.op);
            print_expr(out, *e.items[1]);
            return;
        case ExprKind::Call:
            out += e.text;
            out += '(';
            list(e.items);
            out += ')';
            return;
        case ExprKind::Cast:
            out += '(';
            out += cast_kind_name(e.cast);
            out += ')';
            print_expr(out, *e.items[0]);
            return;
    }
}

class Printer {
public:
    std::string run(const ParsedFile& file) {
        for (const StmtPtr& s : file.statements) statement(*s, 0);
        comments_on_own_lines(file.comments_end, 0);
        return std::move(out_);
    }

private:
    // Starts a line at `depth`, with the blank line above it if asked and
    // not at the start of a block.
    void begin_line(int depth, bool blank_line_before) {
        if (blank_line_before && !block_start_) out_ += '\n';
        out_.append(static_cast<size_t>(depth) * kIndent, ' ');
        block_start_ = false;
    }

    void comments_on_own_lines(const std::vector<Comment>& comments, int depth) {
        for (const Comment& c : comments) {
            begin_line(depth, c.blank_line_before());
            out_ += c.text;
            out_ += '\n';
        }
    }

    void end_line(const std::vector<Comment>& comments) {
        for (size_t i = 0; i < comments.size(); ++i) {
            out_ += i ? " " : "  ";
            out_ += comments[i].text;
        }
        out_ += '\n';
    }

    // `value` starting at column `column`: on one line, or, when that passes
    // the width and the value is a vector or call, filled over several lines
    // indented to `continuation`. `after` is what follows the value (";").
    static std::string value_text(const Expr& value, size_t column, size_t continuation, size_t after) {
        std::string one_line;
        print_expr(one_line, value);
        const bool list = value.kind == ExprKind::Vector || value.kind == ExprKind::Call;
        if (column + one_line.size() + after <= kPrintWidth || !list || value.items.size() < 2) return one_line;
        std::string out = value.kind == ExprKind::Call ? value.text + "(" : "(";
        size_t col = column + out.size();
        for (size_t i = 0; i < value.items.size(); ++i) {
            std::string item;
            print_expr(item, *value.items[i]);
            const bool last = i + 1 == value.items.size();
            item += last ? ")" : ",";
            const size_t width = item.size() + (last ? after : 0);
            if (i > 0) {
                if (col + 1 + width <= kPrintWidth) {
                    out += ' ';
                    ++col;
                } else {
                    out += '\n';
                    out.append(continuation, ' ');
                    col = continuation;
                }
            }
            out += item;
            col += item.size();
        }
        return out;
    }

    // The text of a statement up to its end (";" or " {"), from column `column`.
    static std::string head(const Stmt& s, size_t column, size_t continuation) {
        auto assignment = [&](std::string lhs) {
            std::string text = lhs + " = ";
            const size_t after = s.values.empty() ? 1 : 0;
            text += value_text(*s.value, column + text.size(), continuation, after);
            for (const ExprPtr& more : s.values) text += ", " + print_expression(*more);
            return text + ";";
        };
        const std::string kind = block_kind_name(s.block);
        switch (s.kind) {
            case StmtKind::Assign: return assignment(s.field);
            case StmtKind::Arrow: return assignment(kind + " " + s.name.str() + "->" + s.field);
            case StmtKind::Connect: return "connect " + s.connect_from.str() + " to " + s.connect_to.str() + ";";
            case StmtKind::Include: return "include " + quote_string(s.file) + ";";
            case StmtKind::Block: return kind + " " + s.name.str() + (s.has_body ? " {" : ";");
            case StmtKind::Instantiate: {
                std::string text = kind + " [" + quote_string(s.file) + "]";
                if (!s.args.empty()) {
                    text += " (";
                    for (size_t i = 0; i < s.args.size(); ++i) text += (i ? ", " : "") + print_expression(*s.args[i]);
                    text += ")";
                }
                return text + " " + s.name.str() + (s.has_body ? " {" : ";");
            }
            case StmtKind::FileHeader: {
                std::string text = kind;
                if (!s.params.empty()) {
                    text += " (";
                    for (size_t i = 0; i < s.params.size(); ++i) text += (i ? ", " : "") + s.params[i];
                    text += ")";
                }
                return text + " {";
            }
        }
        return {};
    }

    void statement(const Stmt& s, int depth) {
        comments_on_own_lines(s.comments_before, depth);
        begin_line(depth, s.blank_line_before);
        const size_t column = static_cast<size_t>(depth) * kIndent;
        out_ += head(s, column, column + kIndent);
        const bool body = s.has_body && (s.kind == StmtKind::Block || s.kind == StmtKind::Instantiate ||
                                         s.kind == StmtKind::FileHeader);
        if (!body) {
            end_line(s.comments_after);
            return;
        }
        if (s.body.empty() && s.comments_open.empty() && s.comments_close.empty()) {
            out_ += "}";  // after " {": an empty block
            end_line(s.comments_after);
            return;
        }
        end_line(s.comments_open);
        block_start_ = true;
        for (const StmtPtr& inner : s.body) statement(*inner, depth + 1);
        comments_on_own_lines(s.comments_close, depth + 1);
        block_start_ = false;
        begin_line(depth, false);
        out_ += "}";
        end_line(s.comments_after);
    }

    std::string out_;
    bool block_start_ = true;  // nothing printed yet in this block (or file)
};

}  // namespace

std::string quote_string(const std::string& text) {
    std::string q = "\"";
    for (char c : text) {
        if (c == '"' || c == '\\') q += '\\';
        q += c;
    }
    return q + "\"";
}

std::string print_expression(const Expr& e) {
    std::string out;
    print_expr(out, e);
    return out;
}

std::string print_file(const ParsedFile& file) { return Printer().run(file); }

}  // namespace peabody
