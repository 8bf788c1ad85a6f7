// Motion evaluation (A.3.11): the scene state at any time, as a pure
// function of that time (docs/motion.md).
//
// Every executed motion drives one channel: a joint ("joint"), a figure's
// location ("figure", "figure path"), a path's point site ("path",
// "figure path"), a light's colour ("light") or a camera ("camera"). On each
// channel motions are ordered by start time (ties: the order written), and
// the rule is
//
//     value(t) = initial                          before the first motion starts
//     value(t) = step_k(S_k, s_k(t))              k = the last motion started by t
//     S_k      = value(start_k) of the motions before k
//
// so a motion starts from the pose at its start time (whatever earlier
// motions did until then) and overrides them from its start on. The start
// values S_k do not depend on t: they are computed once, and frame f is posed
// directly, never by stepping through earlier frames.
#pragma once

#include <map>
#include <optional>
#include <utility>
#include <vector>

#include "core/posing.h"
#include "core/scene.h"
#include "core/spline.h"
#include "motion/velocity.h"

namespace peabody {

class Animation {
public:
    // The scene must be resolved without errors and outlive the animation.
    explicit Animation(const Scene& scene);

    SceneState state_at(double t) const;
    // The same into `state`, whatever it held: a state filled frame after
    // frame keeps its vectors' memory, so after the first frame this
    // allocates nothing (but to pose a figure of more than 16 segments that
    // a figure path is on).
    void state_at(double t, SceneState& state) const;

    // [first start, last end] of the executed motions; none without any.
    std::optional<std::pair<double, double>> span() const { return span_; }
    size_t executed_motions() const { return executed_; }

    struct Timing {
        double start = 0, duration = 0;
        VelocityControl control = VelocityControl::Constant;
        double progress(double t) const { return motion_progress(control, start, duration, t); }
    };
    // What a camera motion moves: the camera's transform and vrpd.
    struct CameraValue {
        Transform global;
        double vrpd = 0;
    };

private:
    template <class Value, class Goal>
    struct Step {
        Timing timing;
        Goal goal;
        Value start;  // S_k
    };
    template <class Value, class Goal>
    struct Channel {
        Value initial;
        std::vector<Step<Value, Goal>> steps;  // by start time, then as written
        const Step<Value, Goal>* active(double t) const;
    };

    struct JointGoal {
        JointState target;
    };
    struct LightGoal {
        bool from_current = false;
        Imath::V3d start, end;
    };
    struct PathGoal {
        bool reverse = false;
    };
    // A figure's location: a "figure" motion's goal, or a "figure path" on
    // a path segment of another figure.
    struct LocationGoal {
        bool on_path = false;
        Transform target;
        int path_figure = -1, path_segment = -1;
        bool reverse = false;
    };

    struct JointChannel {
        int joint = -1;
        Channel<JointState, JointGoal> channel;
    };
    struct LightChannel {
        int segment = -1;
        Channel<Imath::V3d, LightGoal> channel;
    };
    struct PointChannel {
        int segment = -1, site = -1;
        Channel<int, PathGoal> channel;  // the value is unused: a path needs no start
    };
    struct FigureChannels {
        std::vector<JointChannel> joints;
        std::vector<LightChannel> lights;
        std::vector<PointChannel> points;
        Channel<Transform, LocationGoal> location;
    };

    void add_motion(const Motion& m);
    void compute_start_values();
    // Figures in the order the figure paths need them: a figure after the
    // figures it follows.
    void order_figures();
    // The state of the figures at order positions [0, upto) at time t;
    // `state` holds the initial state of those figures on entry.
    void evaluate(double t, size_t upto, SceneState& state) const;
    Transform location_value(const Step<Transform, LocationGoal>& step, double t, const SceneState& state) const;
    Transform path_point(int figure, int segment, double tau, const SceneState& state) const;

    const Scene& scene_;
    SceneState initial_;
    std::vector<FigureChannels> figures_;
    std::vector<Channel<CameraValue, CameraValue>> cameras_;  // by camera in the state
    std::map<std::pair<int, int>, PathSpline> splines_;       // by (figure, segment) of each path in use
    std::vector<size_t> order_;
    std::optional<std::pair<double, double>> span_;
    size_t executed_ = 0;
};

}  // namespace peabody
