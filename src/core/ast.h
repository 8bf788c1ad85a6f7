// Syntax tree of a peabody file, before any name or unit is resolved.
//
// The parser builds it from tokens; the loader walks it as the reference
// describes reading a file: a sequential stream of assignments (A.3). The
// tree also keeps what only a printer needs (`peabody fmt`, src/core/printer.h):
// each number's spelling and the comments, attached to the statements they
// stand beside. The loader ignores both.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/source.h"
#include "core/units.h"

namespace peabody {

// {"fred", "arm"} -> "fred.arm".
std::string join_dotted(const std::vector<std::string>& parts);

// A dotted name such as `fred.arm.base`, each part with its position.
struct QualifiedName {
    std::vector<std::string> parts;
    std::vector<SourceLoc> locs;
    SourceLoc loc() const { return locs.empty() ? SourceLoc{} : locs.front(); }
    std::string str() const;
};

// A comment as written, `// ...` (without its newline) or `/* ... */`.
struct Comment {
    SourceLoc loc;
    std::string text;
    // Line breaks between the token or comment before it and this one
    // (counted up to 2): 0 means it shares that one's line, 2 or more means a
    // blank line stands above it.
    uint8_t newlines_before = 0;
    bool blank_line_before() const { return newlines_before >= 2; }
};

enum class CastKind { Site, Segment, Figure, Joint, Node, Face };
const char* cast_kind_name(CastKind k);

struct Expr;
using ExprPtr = std::unique_ptr<Expr>;

enum class ExprKind { Number, String, Name, Vector, Paren, Negate, Binary, Call, Cast };
enum class BinaryOp { Add, Sub, Mul, Div, Pow };

struct Expr {
    ExprKind kind;
    SourceLoc loc;         // the first token, or the operator for Binary
    double number = 0;     // Number: value in internal units
    Dim dim;               // Number: dimension of its unit (bare if none)
    bool has_unit = false;
    std::string spelling;  // Number: the literal as written, unit included ("10deg", "1.5e-3m")
    std::string text;      // String: contents; Call: function name
    QualifiedName name;    // Name, Cast operand name
    BinaryOp op = BinaryOp::Add;
    CastKind cast = CastKind::Site;
    std::vector<ExprPtr> items;  // Vector/Call: elements; Paren/Negate/Cast: [0]; Binary: [0],[1]
    int height = 1;              // levels in this tree (a leaf is 1); bounded by InputLimits::expression_depth
};

// Where an expression begins (a Binary's own loc is its operator).
SourceLoc expr_start(const Expr& e);

struct Stmt;
using StmtPtr = std::unique_ptr<Stmt>;

enum class StmtKind {
    Assign,       // name = value;  (a field of the enclosing block, or a variable)
    Block,        // kind name { body }   or   kind name;
    Arrow,        // kind name -> field = value;
    Connect,      // connect a.b to c.d;
    Include,      // include "file";
    Instantiate,  // kind ["file"] (args) name [ { body } ] ;   (figure, posture, postureref, motiongroup)
    FileHeader,   // kind (params) { body }   the single block of a figure/posture/motion group file
};

// Construct keywords that open blocks.
enum class BlockKind { Figure, Segment, Site, Joint, Light, Attribute, Constraint, Motion, MotionGroup, Posture, PostureRef, Camera };
const char* block_kind_name(BlockKind k);

struct Stmt {
    StmtKind kind;
    SourceLoc loc;  // the statement's first token
    BlockKind block = BlockKind::Figure;
    QualifiedName name;            // Block/Arrow/Instantiate: the construct's name
    std::string field;             // Assign/Arrow: the field or variable name
    SourceLoc field_loc;
    ExprPtr value;                 // Assign/Arrow: the value
    std::vector<ExprPtr> values;   // Assign of `attributes = a, b;`: extra comma-separated values
    QualifiedName connect_from, connect_to;  // Connect
    std::string file;              // Include/Instantiate: the file name
    SourceLoc file_loc;
    std::vector<ExprPtr> args;     // Instantiate: arguments
    std::vector<std::string> params;  // FileHeader: parameter names
    std::vector<SourceLoc> param_locs;
    bool has_body = false;         // Block/Instantiate/FileHeader: a { } body was given
    std::vector<StmtPtr> body;

    // Comments, in reading order, for the printer (docs/fmt.md):
    std::vector<Comment> comments_before;  // on lines of their own above it, then any inside its header or value
    std::vector<Comment> comments_after;   // on the line where it ends, after its ';' or '}'
    std::vector<Comment> comments_open;    // body: on the line of its '{'
    std::vector<Comment> comments_close;   // body: on lines of their own before its '}'
    bool blank_line_before = false;        // a blank line stands between it and what comes before
};

struct ParsedFile {
    std::vector<StmtPtr> statements;
    std::vector<Comment> comments_end;  // after the last statement
};

}  // namespace peabody
