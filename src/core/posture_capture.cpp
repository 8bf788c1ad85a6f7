#include "core/posture_capture.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>

#include <fmt/format.h>

#include "core/posture_numbers.h"
#include "core/transform.h"
#include "core/units.h"

namespace peabody {

namespace {

// A transform written needs to be rigid to within rounding; anything
// further off scales or shears, which xyz(...) * trans(...) cannot say.
constexpr double kRigidTolerance = 1e-9;

// ---- building the tree ----

ExprPtr finish(ExprPtr e) {
    int below = 0;
    for (const ExprPtr& item : e->items) below = std::max(below, item->height);
    e->height = below + 1;
    return e;
}

ExprPtr make(ExprKind kind, std::vector<ExprPtr> items = {}) {
    auto e = std::make_unique<Expr>();
    e->kind = kind;
    e->items = std::move(items);
    return finish(std::move(e));
}

// A literal in `unit` ("deg", "cm") or bare (empty unit) with the digits
// chosen (posture_numbers.h), negative values as the parser reads them: a
// minus before the number.
ExprPtr number(const WrittenNumber& n, std::string_view unit = {}) {
    const std::optional<Unit> u = unit.empty() ? std::nullopt : find_unit(unit);
    auto e = make(ExprKind::Number);
    e->spelling = n.digits + std::string(unit);
    e->number = std::strtod(n.digits.c_str(), nullptr) * n.factor;
    if (u) {
        e->dim = u->dim;
        e->has_unit = true;
    }
    if (n.negative) {
        std::vector<ExprPtr> inner;
        inner.push_back(std::move(e));
        return make(ExprKind::Negate, std::move(inner));
    }
    return e;
}

ExprPtr call(std::string name, std::vector<ExprPtr> args) {
    auto e = make(ExprKind::Call, std::move(args));
    e->text = std::move(name);
    return e;
}

template <typename... Items>
std::vector<ExprPtr> items_of(Items... items) {
    std::vector<ExprPtr> v;
    (v.push_back(std::move(items)), ...);
    return v;
}

// (a, b, ...): a Paren for one value, as the parser reads `(30deg)`.
ExprPtr vector(std::vector<ExprPtr> items) {
    return make(items.size() == 1 ? ExprKind::Paren : ExprKind::Vector, std::move(items));
}

QualifiedName qualified(std::vector<std::string> parts) {
    QualifiedName n;
    n.parts = std::move(parts);
    n.locs.resize(n.parts.size());
    return n;
}

// xyz(Adeg, Bdeg, Cdeg) * trans(Xcm, Ycm, Zcm), the rotation left out when
// there is none (or its angles are written 0), as Jack writes site
// locations (A.3.3).
ExprPtr transform_expr(const WrittenTransform& d) {
    const auto& n = d.numbers;
    ExprPtr t = call("trans", items_of(number(n[3], "cm"), number(n[4], "cm"), number(n[5], "cm")));
    if (!d.has_rotation()) return t;
    ExprPtr r = call("xyz", items_of(number(n[0], "deg"), number(n[1], "deg"), number(n[2], "deg")));
    auto product = make(ExprKind::Binary, items_of(std::move(r), std::move(t)));
    product->op = BinaryOp::Mul;
    return product;
}

StmtPtr assign(std::string field, ExprPtr value) {
    auto s = std::make_unique<Stmt>();
    s->kind = StmtKind::Assign;
    s->field = std::move(field);
    s->value = std::move(value);
    return s;
}

StmtPtr arrow(BlockKind kind, std::vector<std::string> name, std::string field, ExprPtr value) {
    auto s = std::make_unique<Stmt>();
    s->kind = StmtKind::Arrow;
    s->block = kind;
    s->name = qualified(std::move(name));
    s->field = std::move(field);
    s->value = std::move(value);
    return s;
}

// Control bytes would end a `//` comment's line early.
std::string comment_line(const std::string& text) {
    std::string out = "// " + text;
    for (char& c : out)
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
    while (!out.empty() && out.back() == ' ') out.pop_back();
    return out;
}

class Capture {
public:
    Capture(const PoseView& view, size_t figure, double time, DiagnosticSink& sink)
        : scene_(view.scene()),
          f_(view.figure(figure).description()),
          figure_(figure),
          state_(view.figure(figure).state()),
          time_(time),
          sink_(sink) {}

    std::vector<StmtPtr> body() {
        std::vector<StmtPtr> out;
        const WrittenPose w = written_pose(f_, state_);
        root(out);
        out.push_back(assign("location",
                             transform(state_.location, w.location, f_.location_loc.valid() ? f_.location_loc : f_.loc,
                                       fmt::format("the location of figure '{}'", f_.name))));
        for (size_t i = 0; i < f_.joints.size(); ++i) out.push_back(joint(f_.joints[i], state_.joints[i], w, i));
        for (size_t k = 0; k < state_.moved_sites.size(); ++k) {
            const SiteMove& m = state_.moved_sites[k];
            const Segment& s = f_.segments[static_cast<size_t>(m.segment)];
            const Site& site = s.sites[static_cast<size_t>(m.site)];
            out.push_back(arrow(BlockKind::Site, {s.name, site.name}, "location",
                                transform(m.location, w.site_locations[k], site.loc,
                                          fmt::format("the location of site '{}.{}'", s.name, site.name))));
        }
        for (size_t i = 0; i < f_.segments.size() && i < state_.light_colors.size(); ++i) {
            const Segment& s = f_.segments[i];
            const Imath::V3d& c = state_.light_colors[i];
            if (!s.is_light || c == s.light_color) continue;
            // Colours do not place anything: exact.
            out.push_back(arrow(BlockKind::Light, {s.name}, "color",
                                vector(items_of(number(written_exactly(c.x)), number(written_exactly(c.y)),
                                                number(written_exactly(c.z))))));
        }
        warn_not_captured();
        return out;
    }

private:
    void root(std::vector<StmtPtr>& out) {
        if (f_.root_segment < 0) return;
        const Segment& s = f_.segments[static_cast<size_t>(f_.root_segment)];
        if (f_.root_site < 0) {
            // A posture's root names a site; without one the figure reading
            // the posture keeps its own root, which the location may not fit.
            sink_.warning(f_.loc, fmt::format("figure '{}' is rooted at the origin of segment '{}', which has no site "
                                              "to name: the posture has no root, so it places the figure right only "
                                              "where that is the root too",
                                              f_.name, s.name));
            return;
        }
        auto name = make(ExprKind::Name);
        name->name = qualified({s.name, s.sites[static_cast<size_t>(f_.root_site)].name});
        out.push_back(assign("root", std::move(name)));
    }

    // `written`, warning first when `m` is more than it can say.
    ExprPtr transform(const Transform& m, const WrittenTransform& written, SourceLoc at, const std::string& what) {
        const double error = rigid_error(m, decompose_xyz_trans(m));
        if (!(error <= kRigidTolerance))
            sink_.warning(at, fmt::format("{} at {}sec is not a rotation and a translation (it scales or shears, "
                                          "by up to {:g}); the posture writes only its rotation and translation",
                                          what, time_, error));
        return transform_expr(written);
    }

    StmtPtr joint(const Joint& j, const JointState& s, const WrittenPose& w, size_t index) {
        ExprPtr value;
        if (j.has_type) {
            std::vector<ExprPtr> values;
            for (size_t i = 0; i < j.type.size(); ++i)
                values.push_back(number(w.joint_values[index][i], j.type[i].translation ? "cm" : "deg"));
            value = vector(std::move(values));
        } else {
            value = transform(s.free_transform, w.joint_transforms[index], j.loc,
                              fmt::format("the displacement of joint '{}'", j.name));
        }
        return arrow(BlockKind::Joint, {j.name}, "displacement", std::move(value));
    }

    void warn_not_captured() {
        for (const Constraint& c : scene_.constraints)
            if (c.figure == f_.name)
                sink_.warning(c.loc, fmt::format("constraint '{}' of figure '{}' is not captured: peabody keeps "
                                                 "constraints without solving them, and writes none into a posture",
                                                 c.name, f_.name));
        for (const Motion& m : scene_.motions)
            if (m.type == "hand control" && !m.off && m.figure_index == static_cast<int>(figure_) &&
                m.starttime <= time_)
                sink_.warning(m.loc, fmt::format("motion '{}' (\"hand control\") of figure '{}' has started by {}sec "
                                                 "but is not evaluated (no constraint solver): the posture holds the "
                                                 "pose without it",
                                                 m.name, f_.name, time_));
    }

    const Scene& scene_;
    const Figure& f_;
    size_t figure_;
    const FigureState& state_;
    double time_;
    DiagnosticSink& sink_;
};

}  // namespace

ParsedFile capture_posture(const PoseView& view, size_t figure, double time, const std::vector<std::string>& header,
                           DiagnosticSink& sink) {
    auto block = std::make_unique<Stmt>();
    block->kind = StmtKind::FileHeader;
    block->block = BlockKind::Posture;
    block->has_body = true;
    for (const std::string& line : header) block->comments_before.push_back(Comment{{}, comment_line(line), 1});
    block->body = Capture(view, figure, time, sink).body();
    ParsedFile file;
    file.statements.push_back(std::move(block));
    return file;
}

}  // namespace peabody
