#include "core/psurf_text.h"

#include <fast_float/fast_float.h>
#include <fmt/format.h>

#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

namespace peabody {

namespace {

// A single pass over the buffer with a cursor; no token stream. Psurfs are the
// bulk of a scene's bytes (a scanned body is millions of faces), so the face
// loop touches each byte once and allocates only the output arrays.

enum CharClass : uint8_t {
    kSpace = 1,  // skipped between tokens
    kDigit = 2,
    kDelim = 4,  // may directly follow a number or an index
    kWord = 8,   // letters, digits and '_' inside [option] names
};

constexpr std::array<uint8_t, 256> make_classes() {
    std::array<uint8_t, 256> t{};
    for (unsigned char c : {' ', '\t', '\n', '\r', '\f', '\v'}) t[c] |= kSpace | kDelim;
    for (unsigned char c : {',', ';', '[', ']', '{', '}', '(', ')'}) t[c] |= kDelim;
    for (int c = '0'; c <= '9'; ++c) t[c] |= kDigit | kWord;
    for (int c = 'a'; c <= 'z'; ++c) t[c] |= kWord;
    for (int c = 'A'; c <= 'Z'; ++c) t[c] |= kWord;
    t['_'] |= kWord;
    return t;
}
constexpr std::array<uint8_t, 256> kClasses = make_classes();

inline bool has_class(char c, uint8_t cls) { return (kClasses[static_cast<unsigned char>(c)] & cls) != 0; }

// Thrown at the first error and caught in parse_psurf_text; never escapes it.
struct ParseFailure {
    const char* at;
    std::string message;
};

class PsurfParser {
public:
    PsurfParser(std::string_view text, uint32_t inclusion, DiagnosticSink& sink, const InputLimits& limits,
                std::vector<uint32_t>* face_offsets)
        : begin_(text.data()), p_(text.data()), end_(text.data() + text.size()), inclusion_(inclusion),
          sink_(sink), limits_(limits), face_offsets_(face_offsets) {}

    Psurf parse();
    SourceLoc loc(const char* at) const { return SourceLoc{inclusion_, static_cast<uint32_t>(at - begin_)}; }

private:
    [[noreturn]] void fail(const char* at, std::string message) { throw ParseFailure{at, std::move(message)}; }

    void skip_space();
    std::string describe(const char* at) const;
    std::string_view token_at(const char* at) const;
    std::string_view word();
    std::string option_text(const char* open) const;
    void expect_close(const char* open, std::string_view what);

    void parse_prelude();
    void parse_nodes(uint32_t component);
    double parse_real(const char* context);
    void parse_rgb(const char* open);
    void parse_faces(uint32_t component, size_t first_node);
    uint64_t digits();
    uint32_t parse_attribute(const char* open);
    void note_degenerate(const char* face_begin, uint32_t size);
    void note_node_done(const char* node_begin);
    std::string component_name(uint32_t component) const;

    const char* begin_;
    const char* p_;
    const char* end_;
    uint32_t inclusion_;
    DiagnosticSink& sink_;
    const InputLimits& limits_;
    std::vector<uint32_t>* face_offsets_;  // may be null
    Psurf out_;

    // Degenerate faces: the first kDegenerateShown get a warning each, the rest
    // one summary at the first of them.
    static constexpr uint32_t kDegenerateShown = 10;
    uint64_t degenerate_count_ = 0;
    const char* first_unshown_degenerate_ = nullptr;

    // Node colours: the last completed node may still receive its [rgb].
    bool coloring_ = false;
    const char* open_node_ = nullptr;
    bool open_node_colored_ = false;
    uint64_t uncolored_count_ = 0;
    const char* first_uncolored_ = nullptr;
};

inline void PsurfParser::skip_space() {
    for (;;) {
        while (p_ < end_ && has_class(*p_, kSpace)) ++p_;
        if (p_ == end_ || *p_ != '{') return;
        const void* close = std::memchr(p_ + 1, '}', static_cast<size_t>(end_ - p_ - 1));
        if (close == nullptr) fail(p_, "unterminated comment: this '{' has no matching '}'");
        p_ = static_cast<const char*>(close) + 1;
    }
}

// The text of the token at `at`: one delimiter, or a run of non-delimiters.
std::string_view PsurfParser::token_at(const char* at) const {
    if (at >= end_) return {};
    const char* e = at;
    if (has_class(*e, kDelim)) {
        ++e;
    } else {
        while (e < end_ && !has_class(*e, kDelim) && e - at < 32) ++e;
    }
    return std::string_view(at, static_cast<size_t>(e - at));
}

std::string PsurfParser::describe(const char* at) const {
    if (at >= end_) return "the end of the file";
    std::string_view t = token_at(at);
    std::string shown;
    for (char c : t) {
        auto u = static_cast<unsigned char>(c);
        shown += (u < 0x20 || u == 0x7f) ? fmt::format("\\x{:02x}", u) : std::string(1, c);
    }
    return fmt::format("'{}'", shown);
}

std::string_view PsurfParser::word() {
    const char* s = p_;
    while (p_ < end_ && has_class(*p_, kWord)) ++p_;
    return std::string_view(s, static_cast<size_t>(p_ - s));
}

// An option as written, from its '[' to its ']' when that is near, for messages.
std::string PsurfParser::option_text(const char* open) const {
    const char* e = open + 1;
    while (e < end_ && e - open < 40 && *e != ']' && *e != '\n' && *e != '[') ++e;
    if (e < end_ && *e == ']') return fmt::format("'{}'", std::string_view(open, static_cast<size_t>(e + 1 - open)));
    return describe(open);
}

// After an option's contents: optional space, then ']'.
void PsurfParser::expect_close(const char* open, std::string_view what) {
    skip_space();
    if (p_ == end_) fail(open, fmt::format("unterminated [{}: the file ends before its ']'", what));
    if (*p_ != ']') fail(p_, fmt::format("expected ']' to close [{}, found {}", what, describe(p_)));
    ++p_;
}

std::string PsurfParser::component_name(uint32_t component) const {
    return component == 0 ? std::string("the psurf") : fmt::format("psurf component {}", component + 1);
}

Psurf PsurfParser::parse() {
    if (end_ - begin_ > static_cast<ptrdiff_t>(UINT32_MAX))
        fail(begin_, "psurf file is larger than 4 GiB; positions in it cannot be reported");
    if (p_ == end_) fail(p_, "psurf file is empty");
    skip_space();
    if (p_ == end_) fail(begin_, "psurf file has no nodes: it holds only comments and spaces");

    for (uint32_t component = 0;; ++component) {
        size_t first_node = out_.nodes.size();
        parse_prelude();
        parse_nodes(component);
        parse_faces(component, first_node);
        skip_space();
        if (p_ == end_) break;
        // Only another psurf may follow a face table (A.4: concatenated files).
        char c = *p_;
        bool starts_psurf = c == '[' || c == '.' || c == '-' || c == '+' || has_class(c, kDigit);
        if (!starts_psurf)
            fail(p_, fmt::format("expected another psurf's nodes or the end of the file after the face "
                                 "table, found {}",
                                 describe(p_)));
    }

    if (coloring_ && uncolored_count_ > 0) {
        sink_.warning(loc(first_uncolored_),
                      uncolored_count_ == 1
                          ? fmt::format("the psurf is node-coloured but 1 of its {} nodes has no [rgb], this one; "
                                        "it is white (1,1,1)",
                                        out_.nodes.size())
                          : fmt::format("the psurf is node-coloured but {} of its {} nodes have no [rgb], this "
                                        "one first; they are white (1,1,1)",
                                        uncolored_count_, out_.nodes.size()));
    }
    if (degenerate_count_ > kDegenerateShown) {
        sink_.warning(loc(first_unshown_degenerate_),
                      fmt::format("{} more faces have 1 or 2 vertices, this one first; points and wire edges "
                                  "are loaded but not rendered",
                                  degenerate_count_ - kDegenerateShown));
    }
    return std::move(out_);
}

// `[big]` (A.4.4), allowed before the first node of each component: after
// concatenation, each original file's first line comes before its nodes.
void PsurfParser::parse_prelude() {
    for (;;) {
        skip_space();
        if (p_ == end_ || *p_ != '[') return;
        const char* open = p_++;
        skip_space();
        std::string_view name = word();
        if (name == "big") {
            expect_close(open, "big");
            out_.big = true;
        } else if (name == "rgb") {
            fail(open, "[rgb(...)] must follow the three coordinates of a node");
        } else {
            fail(open, fmt::format("unknown option {} before the nodes: expected [big]", option_text(open)));
        }
    }
}

void PsurfParser::note_node_done(const char* node_begin) {
    // Close the previous node: it can no longer receive an [rgb].
    if (open_node_ != nullptr && !open_node_colored_) {
        if (uncolored_count_++ == 0) first_uncolored_ = open_node_;
    }
    open_node_ = node_begin;
    open_node_colored_ = false;
}

void PsurfParser::parse_nodes(uint32_t component) {
    size_t first_node = out_.nodes.size();
    double xyz[3];
    const char* coord_begin[3] = {nullptr, nullptr, nullptr};
    int coord = 0;
    bool after_comma = false;

    auto incomplete = [&]() {
        uint64_t node_number = out_.nodes.size() - first_node + 1;
        fail(coord_begin[0], fmt::format("node {} has only {} coordinate{}; a node needs 3 (x y z)", node_number,
                                         coord, coord == 1 ? "" : "s"));
    };

    for (;;) {
        skip_space();
        if (p_ == end_) {
            if (after_comma) fail(p_, "the file ends after ','; expected a number");
            fail(p_, "unexpected end of file in the node table: expected ';;' after the nodes");
        }
        char c = *p_;
        if (after_comma && !(has_class(c, kDigit) || c == '.' || c == '-' || c == '+'))
            fail(p_, fmt::format("expected a number after ',', found {}", describe(p_)));
        if (c == ';') {
            if (coord != 0) incomplete();
            if (out_.nodes.size() == first_node) fail(p_, fmt::format("{} has no nodes", component_name(component)));
            const char* first_semi = p_++;
            skip_space();
            if (p_ == end_ || *p_ != ';')
                fail(p_ == end_ ? first_semi : p_,
                     fmt::format("expected a second ';' to end the node table, found {}", describe(p_)));
            ++p_;
            note_node_done(nullptr);  // an [rgb] cannot follow the table end
            return;
        }
        if (c == '[') {
            const char* open = p_++;
            if (coord != 0) incomplete();
            skip_space();
            std::string_view name = word();
            if (name == "rgb") {
                if (out_.nodes.size() == first_node)
                    fail(open, "[rgb(...)] must follow the three coordinates of a node");
                if (open_node_colored_)
                    fail(open, fmt::format("node {} already has an [rgb]", out_.nodes.size() - first_node));
                parse_rgb(open);
            } else if (name == "big") {
                fail(open, "[big] must come before the first node");
            } else {
                fail(open, fmt::format("unknown option {} after a node: expected [rgb(r,g,b)]", option_text(open)));
            }
            continue;
        }
        if (c == ',') {
            // A separator between numbers or nodes, never leading or doubled.
            if (coord == 0 && out_.nodes.size() == first_node) fail(p_, "unexpected ',' before the first node");
            ++p_;
            after_comma = true;
            continue;
        }
        after_comma = false;
        coord_begin[coord] = p_;
        xyz[coord] = parse_real("a node coordinate or ';;'");
        if (++coord == 3) {
            coord = 0;
            if (out_.nodes.size() >= limits_.psurf_nodes)
                fail(coord_begin[0], fmt::format("the psurf has more than {} nodes (the limit psurf-nodes)",
                                                 limits_.psurf_nodes));
            out_.nodes.emplace_back(xyz[0], xyz[1], xyz[2]);
            if (coloring_) out_.node_colors.emplace_back(1.0f, 1.0f, 1.0f);
            note_node_done(coord_begin[0]);
        }
    }
}

// A real at p_: optional sign, digits with or without '.', optional exponent.
double PsurfParser::parse_real(const char* context) {
    const char* start = p_;
    const char* q = p_;
    // fast_float rejects a leading '+'; allow one, but not "+-1".
    if (q < end_ && *q == '+') {
        ++q;
        if (q < end_ && (*q == '+' || *q == '-')) fail(start, fmt::format("malformed number {}", describe(start)));
    }
    double value = 0;
    auto [ptr, ec] = fast_float::from_chars(q, end_, value);
    if (ec != std::errc()) fail(start, fmt::format("expected {}, found {}", context, describe(start)));
    if (ptr < end_ && !has_class(*ptr, kDelim)) fail(start, fmt::format("malformed number {}", describe(start)));
    if (!std::isfinite(value)) {
        // fast_float accepts nan/inf spellings and turns overflow into inf.
        bool spelled = false;
        for (const char* s = q; s < ptr; ++s) spelled |= (*s == 'n' || *s == 'N' || *s == 'i' || *s == 'I');
        if (spelled)
            fail(start, fmt::format("{} is not allowed: psurf numbers must be finite", describe(start)));
        fail(start, fmt::format("number {} is out of range", describe(start)));
    }
    p_ = ptr;
    return value;
}

// `[rgb(r, g, b)]` with the '[' at `open` already consumed; spaces and commas
// are optional inside, like between node coordinates.
void PsurfParser::parse_rgb(const char* open) {
    skip_space();
    if (p_ == end_ || *p_ != '(') fail(p_, fmt::format("expected '(' after 'rgb', found {}", describe(p_)));
    ++p_;
    float rgb[3];
    for (int i = 0; i < 3; ++i) {
        skip_space();
        if (i > 0 && p_ < end_ && *p_ == ',') {
            ++p_;
            skip_space();
        }
        if (p_ == end_ || *p_ == ')' || *p_ == ',')
            fail(p_, fmt::format("expected 3 numbers in rgb(...), found {} before {}", i, describe(p_)));
        const char* number = p_;
        double v = parse_real("an rgb component");
        rgb[i] = static_cast<float>(v);
        if (!std::isfinite(rgb[i])) fail(number, fmt::format("rgb component {} is out of range", describe(number)));
    }
    skip_space();
    if (p_ == end_ || *p_ != ')')
        fail(p_, fmt::format("expected ')' after the 3 numbers of rgb(...), found {}", describe(p_)));
    ++p_;
    expect_close(open, "rgb(...)");

    if (!coloring_) {
        // The first colour makes the psurf node-coloured: every earlier node
        // is white, and counts as uncoloured for the warning.
        coloring_ = true;
        // note_node_done has already counted them as they were closed.
        out_.node_colors.assign(out_.nodes.size(), Imath::V3f(1.0f, 1.0f, 1.0f));
    }
    out_.node_colors.back() = Imath::V3f(rgb[0], rgb[1], rgb[2]);
    open_node_colored_ = true;
}

// A run of digits at p_, saturating well above any valid index so that a
// 30-digit index is reported as out of range rather than wrapping.
inline uint64_t PsurfParser::digits() {
    uint64_t v = 0;
    while (p_ < end_ && has_class(*p_, kDigit)) {
        if (v < (uint64_t{1} << 40)) v = v * 10 + static_cast<uint64_t>(*p_ - '0');
        ++p_;
    }
    return v;
}

uint32_t PsurfParser::parse_attribute(const char* open) {
    skip_space();
    const char* number = p_;
    uint64_t v = digits();
    if (p_ == number || (p_ < end_ && !has_class(*p_, kDelim)))
        fail(number, fmt::format("expected an attribute index (a whole number) after 'attribute', found {}",
                                 describe(number)));
    if (v > kMaxPsurfAttribute)
        fail(number, fmt::format("attribute index {} is too large; the limit is {}", token_at(number),
                                 kMaxPsurfAttribute));
    expect_close(open, "attribute");
    return static_cast<uint32_t>(v);
}

void PsurfParser::note_degenerate(const char* face_begin, uint32_t size) {
    ++degenerate_count_;
    if (degenerate_count_ <= kDegenerateShown) {
        sink_.warning(loc(face_begin),
                      fmt::format("face {} has {} {}; points and wire edges are loaded but not rendered",
                                  out_.face_count(), size, size == 1 ? "vertex" : "vertices"));
    } else if (degenerate_count_ == kDegenerateShown + 1) {
        first_unshown_degenerate_ = face_begin;
    }
}

void PsurfParser::parse_faces(uint32_t component, size_t first_node) {
    const uint64_t node_count = out_.nodes.size() - first_node;
    const auto base = static_cast<uint32_t>(first_node);
    uint32_t attribute = 0;  // A.4.1: 0 until set, then carried over; per component
    out_.component_first_face.push_back(static_cast<uint32_t>(out_.face_count()));

    for (;;) {
        skip_space();
        if (p_ == end_) fail(p_, "unexpected end of file in the face table: expected ';' to end it");
        const char* face_begin = p_;
        if (*p_ == ';') {
            // The empty vertex list ends the table; a second ';' may follow.
            ++p_;
            skip_space();
            if (p_ < end_ && *p_ == ';') ++p_;
            return;
        }

        uint32_t size = 0;
        while (p_ < end_ && has_class(*p_, kDigit)) {
            const char* index_begin = p_;
            uint64_t index = digits();
            if (p_ < end_ && !has_class(*p_, kDelim))
                fail(index_begin, fmt::format("face index {} is not a whole number", describe(index_begin)));
            if (index == 0 || index > node_count) {
                std::string why = index == 0 ? std::string("indices start at 1")
                                             : fmt::format("{} has {} node{}", component_name(component), node_count,
                                                           node_count == 1 ? "" : "s");
                fail(index_begin, fmt::format("face index {} is out of range: {}", token_at(index_begin), why));
            }
            // Past the limit keep counting, so the error can say how many.
            if (size < Psurf::kMaxFaceVertices) out_.face_vertices.push_back(base + static_cast<uint32_t>(index - 1));
            ++size;
            skip_space();
        }
        if (size == 0)
            fail(p_, fmt::format("expected a node index (1 to {}) or ';', found {}", node_count, describe(p_)));
        if (size > Psurf::kMaxFaceVertices)
            fail(face_begin, fmt::format("face {} has {} vertices; the limit is {}", out_.face_count() + 1, size,
                                         Psurf::kMaxFaceVertices));

        bool smooth = false;
        std::string_view last_option;
        while (p_ < end_ && *p_ == '[') {
            const char* open = p_++;
            skip_space();
            std::string_view name = word();
            if (name == "smooth") {
                expect_close(open, "smooth");
                smooth = true;
            } else if (name == "attribute") {
                attribute = parse_attribute(open);
            } else {
                fail(open, fmt::format("unknown face option {}: expected [smooth] or [attribute N]",
                                       option_text(open)));
            }
            last_option = std::string_view(open, static_cast<size_t>(p_ - open));
            skip_space();
        }
        if (p_ == end_)
            fail(p_, fmt::format("unexpected end of file in face {}: expected ';'", out_.face_count() + 1));
        if (*p_ != ';') {
            if (!last_option.empty())
                fail(p_, fmt::format("expected ';' after {}, found {}", last_option, describe(p_)));
            fail(p_, fmt::format("expected a node index (1 to {}), an option or ';' in face {}, found {}", node_count,
                                 out_.face_count() + 1, describe(p_)));
        }
        ++p_;
        if (out_.face_count() >= limits_.psurf_faces)
            fail(face_begin, fmt::format("the psurf has more than {} faces (the limit psurf-faces)",
                                         limits_.psurf_faces));
        if (out_.face_vertices.size() > limits_.psurf_face_vertices)
            fail(face_begin, fmt::format("the psurf's faces have more than {} vertices in all (the limit "
                                         "psurf-face-vertices)",
                                         limits_.psurf_face_vertices));
        out_.face_start.push_back(static_cast<uint32_t>(out_.face_vertices.size()));
        out_.face_attribute.push_back(attribute);
        out_.face_smooth.push_back(smooth ? 1 : 0);
        if (face_offsets_) face_offsets_->push_back(static_cast<uint32_t>(face_begin - begin_));
        if (size < 3) note_degenerate(face_begin, size);
    }
}

}  // namespace

std::optional<Psurf> parse_psurf_text(std::string_view text, uint32_t inclusion, DiagnosticSink& sink,
                                      const InputLimits& limits, std::vector<uint32_t>* face_offsets) {
    PsurfParser parser(text, inclusion, sink, limits, face_offsets);
    try {
        return parser.parse();
    } catch (ParseFailure& failure) {
        // At the end of the file, point just past the last token rather than
        // at an empty line after the final newline.
        const char* at = failure.at;
        const char* end = text.data() + text.size();
        if (at == end)
            while (at > text.data() && has_class(at[-1], kSpace)) --at;
        sink.error(parser.loc(at), std::move(failure.message));
        return std::nullopt;
    }
}

}  // namespace peabody
