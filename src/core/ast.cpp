#include "core/ast.h"

namespace peabody {

std::string join_dotted(const std::vector<std::string>& parts) {
    std::string s;
    for (size_t i = 0; i < parts.size(); ++i) {
        if (i) s += '.';
        s += parts[i];
    }
    return s;
}

std::string QualifiedName::str() const { return join_dotted(parts); }

SourceLoc expr_start(const Expr& e) {
    const Expr* x = &e;
    while (x->kind == ExprKind::Binary) x = x->items[0].get();
    return x->loc;
}

const char* cast_kind_name(CastKind k) {
    switch (k) {
        case CastKind::Site: return "site";
        case CastKind::Segment: return "segment";
        case CastKind::Figure: return "figure";
        case CastKind::Joint: return "joint";
        case CastKind::Node: return "node";
        case CastKind::Face: return "face";
    }
    return "?";
}

const char* block_kind_name(BlockKind k) {
    switch (k) {
        case BlockKind::Figure: return "figure";
        case BlockKind::Segment: return "segment";
        case BlockKind::Site: return "site";
        case BlockKind::Joint: return "joint";
        case BlockKind::Light: return "light";
        case BlockKind::Attribute: return "attribute";
        case BlockKind::Constraint: return "constraint";
        case BlockKind::Motion: return "motion";
        case BlockKind::MotionGroup: return "motiongroup";
        case BlockKind::Posture: return "posture";
        case BlockKind::PostureRef: return "postureref";
        case BlockKind::Camera: return "camera";
    }
    return "?";
}

}  // namespace peabody
