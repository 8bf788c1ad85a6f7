#include "motion/animation.h"

#include <algorithm>
#include <array>
#include <functional>
#include <span>

#include "core/units.h"
#include "motion/interpolate.h"

namespace peabody {

namespace {

Imath::V3d lerp(const Imath::V3d& a, const Imath::V3d& b, double s) { return s >= 1 ? b : a + (b - a) * s; }

// Into `out` (never a or b), reusing its values' memory.
void lerp(const JointState& a, const JointState& b, double s, JointState& out) {
    if (s <= 0) {
        out = a;
        return;
    }
    if (s >= 1) {
        out = b;
        return;
    }
    out.values.resize(std::min(a.values.size(), b.values.size()));
    for (size_t i = 0; i < out.values.size(); ++i) out.values[i] = a.values[i] + (b.values[i] - a.values[i]) * s;
    out.free_transform = interpolate_rigid(a.free_transform, b.free_transform, s);
}

JointState lerp(const JointState& a, const JointState& b, double s) {
    JointState out;
    lerp(a, b, s, out);
    return out;
}

// A camera moves as a figure does; its view reference point depth linearly.
Animation::CameraValue lerp(const Animation::CameraValue& a, const Animation::CameraValue& b, double s) {
    return {interpolate_rigid(a.global, b.global, s), s >= 1 ? b.vrpd : a.vrpd + (b.vrpd - a.vrpd) * s};
}

template <class Steps>
void sort_by_start(Steps& steps) {
    std::stable_sort(steps.begin(), steps.end(),
                     [](const auto& a, const auto& b) { return a.timing.start < b.timing.start; });
}

}  // namespace

template <class Value, class Goal>
const Animation::Step<Value, Goal>* Animation::Channel<Value, Goal>::active(double t) const {
    // The last step started by t; steps are sorted by start.
    auto it =
        std::upper_bound(steps.begin(), steps.end(), t, [](double v, const auto& s) { return v < s.timing.start; });
    return it == steps.begin() ? nullptr : &*(it - 1);
}

Animation::Animation(const Scene& scene) : scene_(scene), initial_(initial_state(scene)) {
    figures_.resize(scene.figures.size());
    for (size_t f = 0; f < scene.figures.size(); ++f) figures_[f].location.initial = initial_.figures[f].location;
    for (const PosedCamera& c : initial_.cameras) cameras_.push_back({CameraValue{c.global, c.vrpd}, {}});
    for (const Motion& m : scene.motions) add_motion(m);
    for (FigureChannels& fc : figures_) {
        for (JointChannel& c : fc.joints) sort_by_start(c.channel.steps);
        for (LightChannel& c : fc.lights) sort_by_start(c.channel.steps);
        for (PointChannel& c : fc.points) sort_by_start(c.channel.steps);
        sort_by_start(fc.location.steps);
    }
    for (auto& c : cameras_) sort_by_start(c.steps);
    // A camera added by camera motions starts where the earliest of them goes.
    for (size_t c = scene.cameras.size(); c < cameras_.size(); ++c) {
        cameras_[c].initial = cameras_[c].steps.front().goal;
        initial_.cameras[c].global = cameras_[c].initial.global;
        initial_.cameras[c].vrpd = cameras_[c].initial.vrpd;
    }
    order_figures();
    compute_start_values();
}

void Animation::add_motion(const Motion& m) {
    if (m.off || m.figure_index < 0) return;
    auto control = velocity_control_named(m.velocity_control);
    Timing timing{m.starttime, m.duration, control.value_or(VelocityControl::Constant)};
    auto note_span = [&] {
        ++executed_;
        const double end = m.starttime + std::max(0.0, m.duration);
        span_ = span_ ? std::pair{std::min(span_->first, m.starttime), std::max(span_->second, end)}
                      : std::pair{m.starttime, end};
    };
    auto point_channel = [&](int figure, int segment) -> PointChannel& {
        FigureChannels& fc = figures_[static_cast<size_t>(figure)];
        for (PointChannel& c : fc.points)
            if (c.segment == segment) return c;
        const Segment& s = scene_.figures[static_cast<size_t>(figure)].segments[static_cast<size_t>(segment)];
        fc.points.push_back(PointChannel{segment, s.path->point_site, {}});
        return fc.points.back();
    };
    auto spline_for = [&](int figure, int segment) {
        const Segment& s = scene_.figures[static_cast<size_t>(figure)].segments[static_cast<size_t>(segment)];
        if (splines_.count({figure, segment})) return true;
        std::optional<PathSpline> spline = path_spline(s);
        if (!spline || s.path->point_site < 0) return false;
        splines_.emplace(std::pair{figure, segment}, std::move(*spline));
        return true;
    };
    const size_t fi = static_cast<size_t>(m.figure_index);
    FigureChannels& fc = figures_[fi];
    const Figure& fig = scene_.figures[fi];
    if (m.type == "joint") {
        for (const peabody::JointGoal& g : m.joint_goals) {
            const Joint& j = fig.joints[static_cast<size_t>(g.joint)];
            if (!j.valid || (j.has_type && j.values.size() != g.values.size())) continue;
            auto it = std::find_if(fc.joints.begin(), fc.joints.end(),
                                   [&](const JointChannel& c) { return c.joint == g.joint; });
            if (it == fc.joints.end()) {
                fc.joints.push_back(JointChannel{g.joint, {initial_.figures[fi].joints[static_cast<size_t>(g.joint)], {}}});
                it = fc.joints.end() - 1;
            }
            JointState target{g.values, j.has_type ? j.free_transform : g.transform};
            it->channel.steps.push_back({timing, JointGoal{std::move(target)}, {}});
        }
        note_span();
    } else if (m.type == "figure") {
        fc.location.steps.push_back({timing, LocationGoal{false, m.goal, -1, -1, false}, {}});
        note_span();
    } else if (m.type == "light") {
        FigureChannels& lc = figures_[static_cast<size_t>(m.segment_figure)];
        auto it = std::find_if(lc.lights.begin(), lc.lights.end(),
                               [&](const LightChannel& c) { return c.segment == m.segment; });
        if (it == lc.lights.end()) {
            const Imath::V3d& color =
                initial_.figures[static_cast<size_t>(m.segment_figure)].light_colors[static_cast<size_t>(m.segment)];
            lc.lights.push_back(LightChannel{m.segment, {color, {}}});
            it = lc.lights.end() - 1;
        }
        it->channel.steps.push_back({timing, LightGoal{m.start_from_current, m.start_color, m.end_color}, {}});
        note_span();
    } else if (m.type == "path" || m.type == "figure path") {
        if (!spline_for(m.segment_figure, m.segment)) return;
        point_channel(m.segment_figure, m.segment).channel.steps.push_back({timing, PathGoal{m.reverse}, 0});
        if (m.type == "figure path" && m.path_figure >= 0)
            figures_[static_cast<size_t>(m.path_figure)].location.steps.push_back(
                {timing, LocationGoal{true, Transform(), m.segment_figure, m.segment, m.reverse}, {}});
        note_span();
    } else if (m.type == "camera") {
        // The cameras of the motion's window; else the camera of that name;
        // else a camera of its own for that window, which starts where the
        // window's earliest camera motion goes (docs/motion.md).
        const CameraValue goal{m.goal, m.vrpd};
        const std::string name = m.window.empty() ? "camera" : m.window;
        bool found = false;
        for (size_t c = 0; c < initial_.cameras.size(); ++c)
            if (initial_.cameras[c].window == m.window && !m.window.empty()) {
                cameras_[c].steps.push_back({timing, goal, {}});
                found = true;
            }
        for (size_t c = 0; c < initial_.cameras.size() && !found; ++c)
            if (initial_.cameras[c].name == name) {
                cameras_[c].steps.push_back({timing, goal, {}});
                found = true;
            }
        if (!found) {
            // Its starting place is set once every motion is in (constructor).
            initial_.cameras.push_back(PosedCamera{name, m.goal, 40 * kDegree, m.vrpd, m.window});
            cameras_.push_back({goal, {}});
            cameras_.back().steps.push_back({timing, goal, {}});
        }
        note_span();
    }
    // "command" and "hand control" are kept, not executed (warned when read).
}

void Animation::order_figures() {
    // Depth first over "figure path" dependencies; the resolver has refused
    // circles, so this terminates.
    std::vector<uint8_t> done(figures_.size(), 0);
    std::function<void(size_t)> visit = [&](size_t f) {
        if (done[f]) return;
        done[f] = 1;
        for (const auto& step : figures_[f].location.steps)
            if (step.goal.on_path) visit(static_cast<size_t>(step.goal.path_figure));
        order_.push_back(f);
    };
    for (size_t f = 0; f < figures_.size(); ++f) visit(f);
}

void Animation::compute_start_values() {
    // Within a channel, S_k is step k-1 evaluated at start_k from S_{k-1}:
    // at start_k step k-1 is the one in force.
    for (FigureChannels& fc : figures_) {
        for (JointChannel& jc : fc.joints) {
            auto& steps = jc.channel.steps;
            for (size_t k = 0; k < steps.size(); ++k) {
                steps[k].start = k == 0 ? jc.channel.initial
                                        : lerp(steps[k - 1].start, steps[k - 1].goal.target,
                                               steps[k - 1].timing.progress(steps[k].timing.start));
            }
        }
        for (LightChannel& lc : fc.lights) {
            auto& steps = lc.channel.steps;
            for (size_t k = 0; k < steps.size(); ++k) {
                const Imath::V3d current = k == 0 ? lc.channel.initial
                                                  : lerp(steps[k - 1].start, steps[k - 1].goal.end,
                                                         steps[k - 1].timing.progress(steps[k].timing.start));
                steps[k].start = steps[k].goal.from_current ? current : steps[k].goal.start;
            }
        }
    }
    for (auto& cc : cameras_) {
        for (size_t k = 0; k < cc.steps.size(); ++k) {
            if (k == 0) {
                cc.steps[k].start = cc.initial;
                continue;
            }
            const auto& prev = cc.steps[k - 1];
            cc.steps[k].start = lerp(prev.start, prev.goal, prev.timing.progress(cc.steps[k].timing.start));
        }
    }
    // Locations last, in dependency order: a step on a path needs the path's
    // figure posed at that time, whose own start values are then known.
    SceneState scratch;
    for (size_t pos = 0; pos < order_.size(); ++pos) {
        auto& channel = figures_[order_[pos]].location;
        for (size_t k = 0; k < channel.steps.size(); ++k) {
            if (k == 0) {
                channel.steps[k].start = channel.initial;
                continue;
            }
            const double t = channel.steps[k].timing.start;
            scratch = initial_;
            evaluate(t, pos, scratch);
            channel.steps[k].start = location_value(channel.steps[k - 1], t, scratch);
        }
    }
}

Transform Animation::path_point(int figure, int segment, double tau, const SceneState& state) const {
    const Figure& f = scene_.figures[static_cast<size_t>(figure)];
    const FigureState& fs = state.figures[static_cast<size_t>(figure)];
    const PathSpline& spline = splines_.at({figure, segment});
    // The path's figure is posed every frame a figure path is in force: a
    // small one on the stack, so that evaluating a frame allocates nothing.
    constexpr size_t kOnStack = 16;
    if (f.segments.size() <= kOnStack) {
        std::array<Transform, kOnStack> buffer;
        const std::span<Transform> global(buffer.data(), f.segments.size());
        pose_figure(f, fs, global);
        return spline.transform(tau) * global[static_cast<size_t>(segment)];
    }
    const std::vector<Transform> global = pose_figure(f, fs);
    return spline.transform(tau) * global[static_cast<size_t>(segment)];
}

Transform Animation::location_value(const Step<Transform, LocationGoal>& step, double t,
                                    const SceneState& state) const {
    const double s = step.timing.progress(t);
    if (!step.goal.on_path) return interpolate_rigid(step.start, step.goal.target, s);
    return path_point(step.goal.path_figure, step.goal.path_segment, step.goal.reverse ? 1 - s : s, state);
}

void Animation::evaluate(double t, size_t upto, SceneState& state) const {
    for (size_t pos = 0; pos < upto; ++pos) {
        const size_t f = order_[pos];
        const FigureChannels& fc = figures_[f];
        FigureState& fs = state.figures[f];  // the initial state: the caller's copy
        for (const JointChannel& jc : fc.joints)
            if (const auto* step = jc.channel.active(t))
                lerp(step->start, step->goal.target, step->timing.progress(t), fs.joints[static_cast<size_t>(jc.joint)]);
        for (const LightChannel& lc : fc.lights)
            if (const auto* step = lc.channel.active(t))
                fs.light_colors[static_cast<size_t>(lc.segment)] =
                    lerp(step->start, step->goal.end, step->timing.progress(t));
        for (const PointChannel& pc : fc.points)
            if (const auto* step = pc.channel.active(t)) {
                const double s = step->timing.progress(t);
                const Transform at =
                    splines_.at({static_cast<int>(f), pc.segment}).transform(step->goal.reverse ? 1 - s : s);
                fs.moved_sites.push_back(SiteMove{pc.segment, pc.site, at});
            }
        // Figures this one follows come earlier in the order: already posed.
        if (const auto* step = fc.location.active(t)) fs.location = location_value(*step, t, state);
    }
}

SceneState Animation::state_at(double t) const {
    SceneState state;
    state_at(t, state);
    return state;
}

void Animation::state_at(double t, SceneState& state) const {
    // Copy-assigning keeps the memory of every vector as large as before.
    state = initial_;
    evaluate(t, order_.size(), state);
    for (size_t c = 0; c < cameras_.size(); ++c)
        if (const auto* step = cameras_[c].active(t)) {
            const CameraValue v = lerp(step->start, step->goal, step->timing.progress(t));
            state.cameras[c].global = v.global;
            state.cameras[c].vrpd = v.vrpd;
        }
}

}  // namespace peabody
