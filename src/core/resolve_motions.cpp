// Reading each motion's data field by its type (A.3.11) and binding the
// figures, joints and segments it names, so that a motion that cannot run is
// reported by `check`, not discovered frame by frame.
#include <algorithm>
#include <cmath>
#include <functional>
#include <tuple>

#include <fmt/format.h>

#include "core/evaluate.h"
#include "core/loader.h"
#include "core/suggest.h"
#include "core/units.h"

namespace peabody {

namespace {

[[noreturn]] void fail(SourceLoc loc, std::string message) { throw EvalError{loc, std::move(message)}; }

// A figure the motion names is not in a file read on its own: it belongs to
// the environment that reads the file, so the motion cannot be checked
// against it, and that is no error.
struct Elsewhere {};

class MotionResolver {
public:
    MotionResolver(Scene& scene, DiagnosticSink& sink) : scene_(scene), sink_(sink) {}

    void run() {
        for (Motion& m : scene_.motions) {
            try {
                resolve(m);
            } catch (const EvalError& e) {
                sink_.error(e.loc, e.message);
                m.figure_index = -1;  // not evaluated
            } catch (const Elsewhere&) {
                m.figure_index = -1;
            }
        }
        check_figure_path_cycles();
    }

private:
    // A "figure path" places a figure by a site of another figure, so those
    // must not depend on each other in a circle (the figure would move itself).
    void check_figure_path_cycles() {
        const size_t n = scene_.figures.size();
        std::vector<std::vector<const Motion*>> follows(n);  // figure -> motions placing it
        for (const Motion& m : scene_.motions)
            if (m.type == "figure path" && !m.off && m.figure_index >= 0 && m.path_figure >= 0)
                follows[static_cast<size_t>(m.path_figure)].push_back(&m);
        std::vector<int> state(n, 0);  // 0 unseen, 1 on the stack, 2 done
        std::vector<const Motion*> chain;
        std::function<bool(size_t)> visit = [&](size_t f) {
            state[f] = 1;
            for (const Motion* m : follows[f]) {
                const size_t g = static_cast<size_t>(m->segment_figure);
                chain.push_back(m);
                if (state[g] == 1) {
                    std::string names;
                    for (const Motion* c : chain) names += (names.empty() ? "" : ", ") + c->name;
                    sink_.error(m->loc, g == f && chain.size() == 1
                                            ? fmt::format("motion '{}' moves figure '{}' along a path on that same figure; "
                                                          "a figure cannot follow a site of its own",
                                                          m->name, scene_.figures[f].name)
                                            : fmt::format("figure path motions place figures by each other in a circle ({})",
                                                          names));
                    return true;
                }
                if (state[g] == 0 && visit(g)) return true;
                chain.pop_back();
            }
            state[f] = 2;
            return false;
        };
        for (size_t f = 0; f < n; ++f) {
            chain.clear();
            if (state[f] == 0 && visit(f)) return;  // one report is enough
        }
    }

    int figure_named(const std::string& name, SourceLoc loc, const std::string& what) {
        auto it = scene_.figure_index.find(name);
        if (it == scene_.figure_index.end()) {
            if (scene_.on_its_own) throw Elsewhere{};
            fail(loc, fmt::format("{} names unknown figure '{}'{}", what, name, did_you_mean_name(name, scene_.figures)));
        }
        return static_cast<int>(it->second);
    }

    // A figure reference: (figure)name, or a string.
    int figure_of(const Value& v, const std::string& what) {
        if (v.kind == ValueKind::String) return figure_named(v.text, v.loc, what);
        if (v.kind == ValueKind::Reference && v.ref.kind == CastKind::Figure && v.ref.path.size() == 1)
            return figure_named(v.ref.path[0], v.loc, what);
        fail(v.loc, fmt::format("{} needs a figure reference such as (figure)name, not {}", what, value_phrase(v)));
    }

    // A construct named by a reference or string, relative to figure `fig`
    // unless qualified with a figure name: returns (figure, name).
    std::pair<int, std::string> named_in(const Value& v, CastKind kind, int fig, const std::string& what) {
        std::vector<std::string> path;
        if (v.kind == ValueKind::String)
            path = split_dots(v.text);
        else if (v.kind == ValueKind::Reference && (v.ref.kind == kind || v.ref.kind == CastKind::Segment))
            path = v.ref.path;
        else
            fail(v.loc, fmt::format("{} needs a {} reference, such as {}ref(figure, \"name\"), not {}", what,
                                    cast_kind_name(kind), cast_kind_name(kind), value_phrase(v)));
        if (path.size() == 2) return {figure_named(path[0], v.loc, what), path[1]};
        if (path.size() == 1) return {fig, path[0]};
        fail(v.loc, fmt::format("{} names '{}'; expected FIGURE.NAME or NAME", what, join_dotted(path)));
    }

    std::vector<Value> items_of(const Motion& m, size_t min, size_t max, const char* form) {
        std::vector<Value> items = m.data->items;
        if (items.size() < min || items.size() > max)
            fail(m.data->loc, fmt::format("the data of a \"{}\" motion is {}; this one has {} value{}", m.type, form,
                                          items.size(), items.size() == 1 ? "" : "s"));
        return items;
    }

    // (figure, segment) of a segment reference.
    std::pair<int, int> segment_of(const Value& v, int fig, const std::string& what) {
        auto [f, name] = named_in(v, CastKind::Segment, fig, what);
        const Figure& figure = scene_.figures[static_cast<size_t>(f)];
        auto it = figure.segment_index.find(name);
        if (it == figure.segment_index.end()) {
            fail(v.loc, fmt::format("{} names unknown segment '{}' of figure '{}'{}", what, name, figure.name,
                                    did_you_mean_name(name, figure.segments)));
        }
        return {f, static_cast<int>(it->second)};
    }

    const Segment& segment(const Motion& m) const {
        return scene_.figures[static_cast<size_t>(m.segment_figure)].segments[static_cast<size_t>(m.segment)];
    }

    // Checked once everything is read: a motion may be declared in pieces,
    // by blocks and '->' statements (A.3.9).
    bool complete(const Motion& m) {
        bool ok = true;
        for (std::string_view required : {"figure", "type", "starttime", "duration", "data"}) {
            if (std::any_of(m.fields.begin(), m.fields.end(), [&](const auto& f) { return f.first == required; })) continue;
            sink_.error(m.loc, fmt::format("motion '{}' has no '{}' field", m.name, required));
            ok = false;
        }
        return ok;
    }

    void resolve(Motion& m) {
        std::string what = fmt::format("motion '{}'", m.name);
        if (!complete(m) || !m.figure || !m.data) {
            m.figure_index = -1;
            return;
        }
        m.figure_index = figure_of(*m.figure, what);
        const Figure& fig = scene_.figures[static_cast<size_t>(m.figure_index)];
        if (m.type == "joint") {
            resolve_joint_data(m, fig, what);
        } else if (m.type == "figure") {
            m.goal = to_transform(items_of(m, 1, 1, "(xform)")[0]);
        } else if (m.type == "camera") {
            std::vector<Value> items = items_of(m, 3, 3, "(xform, window_name, vrpd)");
            m.goal = to_transform(items[0]);
            m.window = to_string_value(items[1], "the window name");
            m.vrpd = to_distance(items[2]);
            if (m.vrpd < 0) fail(items[2].loc, fmt::format("{}: vrpd is a depth and cannot be negative", what));
        } else if (m.type == "light") {
            std::vector<Value> items = items_of(m, 3, 3, "(segment, (start r, g, b), (end r, g, b))");
            std::tie(m.segment_figure, m.segment) = segment_of(items[0], m.figure_index, what);
            const Segment& s = segment(m);
            if (!s.is_light) fail(items[0].loc, fmt::format("{}: segment '{}' is not a light", what, s.name));
            m.start_color = to_triplet(items[1], "the start colour");
            m.start_from_current = m.start_color == Imath::V3d(-1, -1, -1);
            m.end_color = to_triplet(items[2], "the end colour");
        } else if (m.type == "path" || m.type == "figure path") {
            bool figure_path = m.type == "figure path";
            std::vector<Value> items = figure_path ? items_of(m, 3, 3, "(segment, traversal, figure)")
                                                   : items_of(m, 2, 2, "(segment, traversal)");
            std::tie(m.segment_figure, m.segment) = segment_of(items[0], m.figure_index, what);
            const Segment& s = segment(m);
            if (!s.path) fail(items[0].loc, fmt::format("{}: segment '{}' has no path (A.3.3)", what, s.name));
            std::string traversal = to_string_value(items[1], "the traversal");
            if (traversal != "forward" && traversal != "reverse")
                fail(items[1].loc, fmt::format("the traversal is \"forward\" or \"reverse\", not \"{}\"", traversal));
            m.reverse = traversal == "reverse";
            if (figure_path) m.path_figure = figure_of(items[2], what);
        } else if (m.type == "command") {
            std::vector<Value> items = items_of(m, 3, 3, "(preaction JCL, apply JCL, postaction JCL)");
            m.commands.clear();
            for (const Value& v : items) m.commands.push_back(to_string_value(v, "a JCL command"));
            sink_.warning(m.loc, fmt::format("{}: JCL commands are kept but not executed", what));
        } else if (m.type == "hand control") {
            // Its data belongs to the constraint solver, which peabody does
            // not have: kept as written.
            sink_.warning(m.loc, fmt::format("{}: \"hand control\" motions are kept but not evaluated (no constraint solver)", what));
        }
    }

    void resolve_joint_data(Motion& m, const Figure& fig, const std::string& what) {
        const std::vector<Value>& items = m.data->items;
        if (items.empty()) fail(m.data->loc, "the data of a \"joint\" motion is (n, joint1, (displacement1), ...)");
        double n = to_scalar(items[0]);
        if (n < 0 || n != std::floor(n) || n > 100000)
            fail(items[0].loc, fmt::format("the joint count must be a whole number, not {}", format_value(items[0])));
        size_t count = static_cast<size_t>(n);
        if (items.size() != 1 + 2 * count)
            fail(m.data->loc, fmt::format("a \"joint\" motion for {} joint{} has {} data values (n, then a joint and a "
                                          "displacement each); this one has {}",
                                          count, count == 1 ? "" : "s", 1 + 2 * count, items.size()));
        m.joint_goals.clear();
        for (size_t i = 0; i < count; ++i) {
            const Value& ref = items[1 + 2 * i];
            const Value& goal = items[2 + 2 * i];
            auto [f, name] = named_in(ref, CastKind::Joint, m.figure_index, what);
            const Figure& named = scene_.figures[static_cast<size_t>(f)];
            if (f != m.figure_index && !named.joint_index.count(name))
                fail(ref.loc, fmt::format("{} names unknown joint '{}' of figure '{}'{}", what, name, named.name,
                                          did_you_mean_name(name, named.joints)));
            if (f != m.figure_index)
                fail(ref.loc, fmt::format("{} moves figure '{}', but joint '{}' belongs to figure '{}'", what, fig.name,
                                          name, scene_.figures[static_cast<size_t>(f)].name));
            auto it = fig.joint_index.find(name);
            if (it == fig.joint_index.end()) {
                fail(ref.loc, fmt::format("{} names unknown joint '{}' of figure '{}'{}", what, name, fig.name,
                                          did_you_mean_name(name, fig.joints)));
            }
            const Joint& joint = fig.joints[it->second];
            JointGoal g;
            g.joint = static_cast<int>(it->second);
            if (!joint.has_type) {
                g.transform = to_transform(goal);
            } else {
                std::vector<Value> values = to_list(goal);
                if (values.size() != joint.type.size())
                    fail(goal.loc, fmt::format("joint '{}' has {} degree{} of freedom ({}), but the goal has {} value{}",
                                               name, joint.type.size(), joint.type.size() == 1 ? "" : "s",
                                               format_joint_type(joint.type), values.size(), values.size() == 1 ? "" : "s"));
                for (size_t k = 0; k < values.size(); ++k) {
                    g.values.push_back(joint.type[k].translation ? to_distance(values[k]) : to_angle(values[k]));
                    // Reported like a displacement, never clamped (docs/language.md).
                    const double v = g.values.back();
                    auto text = [&](double x) {
                        return joint.type[k].translation ? fmt::format("{:g}cm", x) : fmt::format("{:g}deg", x / kDegree);
                    };
                    if (k < joint.upper.size() && joint.upper[k] && v > *joint.upper[k] + 1e-9)
                        sink_.warning(values[k].loc, fmt::format("{}: goal {} for degree of freedom {} of joint '{}' is above "
                                                                 "its upper limit {}", what, text(v), k + 1, name,
                                                                 text(*joint.upper[k])));
                    if (k < joint.lower.size() && joint.lower[k] && v < *joint.lower[k] - 1e-9)
                        sink_.warning(values[k].loc, fmt::format("{}: goal {} for degree of freedom {} of joint '{}' is below "
                                                                 "its lower limit {}", what, text(v), k + 1, name,
                                                                 text(*joint.lower[k])));
                }
            }
            m.joint_goals.push_back(std::move(g));
        }
    }

    Scene& scene_;
    DiagnosticSink& sink_;
};

}  // namespace

void resolve_motions(Scene& scene, DiagnosticSink& sink) { MotionResolver(scene, sink).run(); }

}  // namespace peabody
