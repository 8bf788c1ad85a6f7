// The scene description: every construct of an environment after reading,
// with names and units resolved, positions kept, and nothing depending on time
// (text -> syntax tree -> scene description -> pose at a time, core/pose.h).
//
// Built by the loader (load_scene), then completed by resolve_scene, which
// binds references (joint sites, roots, attributes, psurfs) and plans how each
// figure is posed. Fields under "resolved" are valid only after that.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/psurf.h"
#include "core/source.h"
#include "core/transform.h"
#include "core/value.h"

namespace peabody {

// A site named relative to a figure: [segment, site], or [figure, segment,
// site] as written; resolved against the figure when the scene is complete.
struct SiteRef {
    std::vector<std::string> path;
    SourceLoc loc;
    std::string str() const;
};

// Fields of Table A.1 that the language accepts and keeps but peabody does not
// use (mass, stiffness, transparency, ...), in the order written.
using ExtraFields = std::vector<std::pair<std::string, Value>>;

struct Site {
    std::string name;
    SourceLoc loc;  // first declaration
    Transform location;  // relative to its segment (identity by default)
};

// Surface material as the shader uses it (docs/conventions.md "Shading").
struct Material {
    Imath::V3d ambient{0.2, 0.2, 0.2};
    Imath::V3d diffuse{0.8, 0.8, 0.8};
    Imath::V3d specular{0, 0, 0};
    double glossiness = 20;
};

struct Attribute {
    std::string name;
    SourceLoc loc;
    // As written: each colour either a triplet or a scalar times rgb (A.3.7).
    std::optional<Imath::V3d> ambient, diffuse, specular, rgb;
    std::optional<double> ambient_scalar, diffuse_scalar, specular_scalar, glossiness;
    ExtraFields extra;
};

// The documented defaults for what an attribute leaves unset (docs/language.md).
Material material_of(const Attribute& a);

struct NamedRef {
    std::string name;
    SourceLoc loc;
};

struct PathPoint {
    SiteRef site;
    double t = 0;
};

// A.3.3: `path = ("spline", n, (site)point, (site)pnt0, t0, ...)`.
struct Path {
    std::string method;
    int samples = 31;
    SiteRef point;
    std::vector<PathPoint> points;
    SourceLoc loc;
    // resolved: site indices in the segment
    int point_site = -1;
    std::vector<int> point_sites;
};

struct Segment {
    std::string name;
    SourceLoc loc;
    std::vector<Site> sites;
    std::unordered_map<std::string, size_t> site_index;

    std::string psurf_file;  // as written
    SourceLoc psurf_loc;
    std::string psurf_dir;   // folder of the file that named it (search starts there)
    std::vector<NamedRef> attribute_names;
    SourceLoc attributes_loc;
    std::vector<Attribute> attributes;  // attributes declared inside this segment block

    bool is_light = false;
    Imath::V3d light_color{1, 1, 1};
    Imath::V3d light_ambient{0, 0, 0};

    std::optional<Path> path;
    ExtraFields extra;

    // resolved
    std::shared_ptr<const Psurf> psurf;
    std::string psurf_path;           // the file actually read (a .bps for a .pss, maybe); found only, without load_psurfs
    std::vector<Material> materials;  // one per attribute name, in order

    Site* find_site(const std::string& n);
    const Site* find_site(const std::string& n) const;
    Site& site(const std::string& n, SourceLoc loc);  // find or create
};

struct Joint {
    std::string name;
    SourceLoc loc;
    bool connected = false;
    SiteRef from, to;
    SourceLoc connect_loc;
    bool has_type = false;
    std::vector<JointPrimitive> type;
    SourceLoc type_loc;
    bool type_unbound = false;  // its type uses a parameter without a value (a file on its own): values unchecked
    std::optional<Value> displacement, ulimit, llimit;  // checked when resolved
    ExtraFields extra;

    // resolved
    int from_segment = -1, from_site = -1, to_segment = -1, to_site = -1;
    std::vector<double> values;  // one per primitive (rad or cm) when typed
    Transform free_transform;    // the displacement of a joint without type
    std::vector<std::optional<double>> upper, lower;  // per primitive; nullopt: unbounded
    bool valid = false;          // connects two known sites; only valid joints are posed

    Transform transform() const;  // J: from-site frame to to-site frame
};

Transform joint_transform(const std::vector<JointPrimitive>& type, const std::vector<double>& values);

struct PostureRecord {
    std::string name;
    std::string file;
    std::vector<Value> args;
    bool instantiated = false;  // posture (read and applied) or postureref (kept only)
    SourceLoc loc;
};

struct Constraint {
    std::string name;
    std::string figure;  // empty for a top-level constraint
    SourceLoc loc;
    std::optional<Value> type, end, goal, startjoint, weight;
    ExtraFields extra;  // tolerance
};

// One step of posing a figure: across `joint`, from a placed segment to
// `segment`; forward = walking the joint in its own direction (from -> to).
// joint -1 starts a tree: `segment` is placed from the figure's location.
struct PoseStep {
    int joint = -1;
    bool forward = true;
    int segment = -1;
};

struct Figure {
    std::string name;
    SourceLoc loc;
    std::string figure_file;  // the figure file it was instantiated from, if any
    std::string archive;
    std::vector<Segment> segments;
    std::unordered_map<std::string, size_t> segment_index;
    std::vector<Joint> joints;
    std::unordered_map<std::string, size_t> joint_index;
    std::vector<Attribute> attributes;
    std::optional<SiteRef> root;
    Transform location;
    SourceLoc location_loc;
    std::vector<PostureRecord> postures;
    ExtraFields extra;

    // resolved
    int root_segment = -1, root_site = -1;  // root_site -1: the segment origin
    std::vector<PoseStep> plan;              // in posing order from the root
    std::vector<uint8_t> reachable;          // per segment

    Segment* find_segment(const std::string& n);
    const Segment* find_segment(const std::string& n) const;
    Segment& segment(const std::string& n, SourceLoc loc);  // find or create
    Joint* find_joint(const std::string& n);
    Joint& joint(const std::string& n, SourceLoc loc);
};

// A goal of a "joint" motion: the joint and its goal displacement.
struct JointGoal {
    int joint = -1;              // in the motion's figure
    std::vector<double> values;  // per degree of freedom (rad or cm), typed joints
    Transform transform;         // the goal of a joint without type
};

struct Motion {
    std::string name;
    std::string group;  // "default" for top-level motions
    SourceLoc loc;
    std::optional<Value> figure;
    std::string type;
    double starttime = 0, duration = 0;
    bool off = false;
    std::string velocity_control = "constant";
    std::optional<Value> data;
    std::vector<std::pair<std::string, SourceLoc>> fields;  // in the order written, every declaration
    size_t declaration_begin = 0;  // fields[declaration_begin...] are the declaration being read

    // resolved: the data field read by the motion's type (A.3.11)
    int figure_index = -1;
    std::vector<JointGoal> joint_goals;  // "joint"
    Transform goal;                      // "figure", "camera": the goal global transform
    std::string window;                  // "camera"
    double vrpd = 0;                     // "camera" (cm)
    int segment_figure = -1, segment = -1;  // "light", "path", "figure path": the segment named
    bool start_from_current = false;     // "light": start colour (-1,-1,-1)
    Imath::V3d start_color, end_color;   // "light"
    bool reverse = false;                // "path", "figure path"
    int path_figure = -1;                // "figure path": the figure moved along the path
    std::vector<std::string> commands;   // "command": pre-action, apply, post-action JCL
};

struct MotionGroup {
    std::string name;
    std::string file;  // empty for an inline group
    std::vector<Value> args;
    SourceLoc loc;
};

// A camera (project extension, docs/language.md): a global transform with the
// site convention, looking down its local -z axis with +y up.
struct Camera {
    std::string name;
    SourceLoc loc;
    Transform location;       // camera frame -> world
    double fov = 0.698131700797732;  // vertical field of view (rad), 40 degrees
    double vrpd = 0;          // view reference point depth (cm); 0: unset
    std::string window;       // the peabody window it belongs to, if named
};

struct PsurfEntry {
    std::string path;
    std::shared_ptr<const Psurf> psurf;
};

struct Scene {
    std::string path;  // the environment file
    // A figure, posture or motion group file read on its own (LoadOptions::
    // file_on_its_own): figures it names but does not hold belong to the
    // environment that reads it, so they are not looked for.
    bool on_its_own = false;
    std::vector<Figure> figures;
    std::unordered_map<std::string, size_t> figure_index;
    std::vector<Attribute> attributes;  // top-level attributes
    std::vector<Constraint> constraints;
    std::vector<Motion> motions;
    std::vector<MotionGroup> motion_groups;
    std::vector<PsurfEntry> psurfs;  // each distinct psurf file, loaded once
    std::vector<Camera> cameras;     // in the order first declared

    Camera* find_camera(const std::string& n);
    const Camera* find_camera(const std::string& n) const;

    Figure* find_figure(const std::string& n);
    const Figure* find_figure(const std::string& n) const;
    Figure& figure(const std::string& n, SourceLoc loc);
};

}  // namespace peabody
