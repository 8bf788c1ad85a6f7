#include "core/inspect.h"
#include "core/spline.h"
#include "core/units.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace peabody {

namespace {

using json = nlohmann::ordered_json;

// Rounding noise is not shown: cos(90deg) = 6e-17 is 0, and 30deg taken to
// radians and back (29.999999999999996) is 30. A value within 1e-10 of a
// number of nine decimals is that number; anything else is kept exactly.
double clean(double v) {
    if (std::abs(v) < 1e-12) return 0.0;
    double r = std::round(v * 1e9) / 1e9;
    return std::abs(r - v) <= 1e-10 * std::max(1.0, std::abs(v)) ? r : v;
}

json matrix_json(const Transform& m) {
    json a = json::array();
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) a.push_back(clean(m[r][c]));
    return a;
}

json vec_json(const Imath::V3d& v) { return json::array({clean(v.x), clean(v.y), clean(v.z)}); }

// A joint value in the units inspect reports: degrees and centimetres.
double user_units(const JointPrimitive& p, double v) { return clean(p.translation ? v : v / kDegree); }

json limits_json(const Joint& j, const std::vector<std::optional<double>>& limits) {
    json a = json::array();
    for (size_t i = 0; i < limits.size(); ++i)
        a.push_back(limits[i] ? json(user_units(j.type[i], *limits[i])) : json(nullptr));
    return a;
}

std::string site_name(const Figure& f, int segment, int site) {
    if (segment < 0) return {};
    const Segment& s = f.segments[static_cast<size_t>(segment)];
    return site < 0 ? s.name : s.name + "." + s.sites[static_cast<size_t>(site)].name;
}

json material_json(const Material& m) {
    return json{{"ambient", vec_json(m.ambient)},
                {"diffuse", vec_json(m.diffuse)},
                {"specular", vec_json(m.specular)},
                {"glossiness", m.glossiness}};
}

}  // namespace

json inspect_json(const PoseView& view) {
    const Scene& scene = view.scene();
    json out;
    out["scene"] = scene.path;
    json figures = json::array();
    for (size_t fi = 0; fi < scene.figures.size(); ++fi) {
        const FigureView fv = view.figure(fi);
        const Figure& f = fv.description();
        json jf;
        jf["name"] = f.name;
        jf["root"] = site_name(f, f.root_segment, f.root_site);
        jf["location"] = matrix_json(fv.location());
        if (!f.figure_file.empty()) jf["figure_file"] = f.figure_file;
        json segments = json::array();
        for (size_t si = 0; si < f.segments.size(); ++si) {
            const SegmentView sv = fv.segment(si);
            const Segment& s = sv.description();
            json js;
            js["name"] = s.name;
            js["psurf"] = s.psurf_file.empty() ? json(nullptr) : json(s.psurf_file);
            if (!s.psurf_path.empty()) js["psurf_path"] = s.psurf_path;
            js["global"] = matrix_json(sv.global());
            json sites = json::array();
            for (size_t k = 0; k < sv.site_count(); ++k)
                sites.push_back(json{{"name", sv.site_name(k)}, {"global", matrix_json(sv.site_global(k))}});
            js["sites"] = std::move(sites);
            json attrs = json::array();
            for (size_t a = 0; a < s.attribute_names.size(); ++a) {
                json ja = material_json(s.materials[a]);
                ja["name"] = s.attribute_names[a].name;
                attrs.push_back(std::move(ja));
            }
            js["attributes"] = std::move(attrs);
            js["light"] = s.is_light;
            js["reachable"] = si < f.reachable.size() && f.reachable[si] != 0;
            if (s.path) {
                json jp;
                jp["method"] = s.path->method;
                jp["samples"] = s.path->samples;
                jp["point"] = s.path->point.str();
                json pts = json::array();
                for (const PathPoint& pp : s.path->points) pts.push_back(json{{"site", pp.site.str()}, {"t", pp.t}});
                jp["points"] = std::move(pts);
                // The n generated samples (A.3.3), placed with the segment.
                json gen = json::array();
                if (std::optional<PathSpline> spline = path_spline(s))
                    for (const Transform& m : spline->samples(s.path->samples)) gen.push_back(matrix_json(m * sv.global()));
                jp["generated"] = std::move(gen);
                js["path"] = std::move(jp);
            }
            segments.push_back(std::move(js));
        }
        jf["segments"] = std::move(segments);
        json joints = json::array();
        for (size_t ji = 0; ji < f.joints.size(); ++ji) {
            const JointView jv = fv.joint(ji);
            const Joint& j = jv.description();
            const JointState& d = jv.displacement();
            json jj;
            jj["name"] = j.name;
            jj["from"] = j.from.str();
            jj["to"] = j.to.str();
            if (j.has_type) {
                jj["type"] = format_joint_type(j.type);
                json values = json::array();
                for (size_t i = 0; i < j.type.size(); ++i)
                    values.push_back(user_units(j.type[i], i < d.values.size() ? d.values[i] : 0.0));
                jj["displacement"] = std::move(values);
                jj["ulimit"] = limits_json(j, j.upper);
                jj["llimit"] = limits_json(j, j.lower);
            } else {
                jj["type"] = nullptr;
                jj["displacement"] = matrix_json(d.free_transform);
                jj["ulimit"] = json::array();
                jj["llimit"] = json::array();
            }
            jj["transform"] = matrix_json(jv.transform());
            joints.push_back(std::move(jj));
        }
        jf["joints"] = std::move(joints);
        json postures = json::array();
        for (const PostureRecord& p : f.postures)
            postures.push_back(json{{"name", p.name}, {"file", p.file}, {"instantiated", p.instantiated}});
        jf["postures"] = std::move(postures);
        figures.push_back(std::move(jf));
    }
    out["figures"] = std::move(figures);
    json lights = json::array();
    for (size_t li = 0; li < view.light_count(); ++li) {
        const LightView l = view.light(li);
        lights.push_back(json{{"figure", l.figure_name()},
                              {"segment", l.segment_name()},
                              {"position", vec_json(l.position())},
                              {"color", vec_json(l.color())},
                              {"ambient", vec_json(l.ambient())}});
    }
    out["lights"] = std::move(lights);
    json cameras = json::array();
    for (size_t ci = 0; ci < view.camera_count(); ++ci) {
        const CameraView c = view.camera(ci);
        cameras.push_back(json{{"name", c.name()},
                               {"global", matrix_json(c.global())},
                               {"fov_deg", clean(c.fov() / kDegree)},
                               {"vrpd", clean(c.vrpd())},
                               {"window", c.window()}});
    }
    out["cameras"] = std::move(cameras);
    json psurfs = json::array();
    for (const PsurfEntry& p : scene.psurfs)
        psurfs.push_back(json{{"file", p.path}, {"nodes", p.psurf->nodes.size()}, {"faces", p.psurf->face_count()}});
    out["psurfs"] = std::move(psurfs);
    json motions = json::array();
    for (const Motion& m : scene.motions)
        motions.push_back(json{{"name", m.name},
                               {"group", m.group},
                               {"figure", m.figure ? json(m.figure->ref.str()) : json(nullptr)},
                               {"type", m.type},
                               {"starttime", m.starttime},
                               {"duration", m.duration},
                               {"off", m.off},
                               {"velocitycontrol", m.velocity_control}});
    out["motions"] = std::move(motions);
    json constraints = json::array();
    for (const Constraint& c : scene.constraints) {
        json jc{{"name", c.name}, {"figure", c.figure.empty() ? json(nullptr) : json(c.figure)}};
        for (const auto& [field, value] : {std::pair{"type", &c.type}, std::pair{"end", &c.end}, std::pair{"goal", &c.goal},
                                           std::pair{"startjoint", &c.startjoint}, std::pair{"weight", &c.weight}})
            jc[field] = *value ? json(format_value(**value)) : json(nullptr);
        constraints.push_back(std::move(jc));
    }
    out["constraints"] = std::move(constraints);
    return out;
}

std::string inspect_text(const PoseView& view) {
    auto matrix = [](const Transform& m) {
        std::string s;
        for (int r = 0; r < 4; ++r) {
            s += r ? " | " : "";
            s += fmt::format("{:.6f} {:.6f} {:.6f} {:.6f}", clean(m[r][0]), clean(m[r][1]), clean(m[r][2]), clean(m[r][3]));
        }
        return s;
    };
    std::string out;
    for (size_t fi = 0; fi < view.figure_count(); ++fi) {
        const FigureView fv = view.figure(fi);
        const Figure& f = fv.description();
        out += fmt::format("figure {} root={}\n  location {}\n", f.name, site_name(f, f.root_segment, f.root_site),
                           matrix(fv.location()));
        for (size_t si = 0; si < fv.segment_count(); ++si) {
            const SegmentView sv = fv.segment(si);
            out += fmt::format("  segment {}{}\n    global {}\n", sv.name(), sv.description().is_light ? " (light)" : "",
                               matrix(sv.global()));
            for (size_t k = 0; k < sv.site_count(); ++k)
                out += fmt::format("    site {} {}\n", sv.site_name(k), matrix(sv.site_global(k)));
        }
        for (size_t ji = 0; ji < fv.joint_count(); ++ji) {
            const JointView jv = fv.joint(ji);
            const Joint& j = jv.description();
            const JointState& d = jv.displacement();
            out += fmt::format("  joint {} {} -> {}", j.name, j.from.str(), j.to.str());
            if (j.has_type) {
                out += " " + format_joint_type(j.type) + " (";
                for (size_t i = 0; i < d.values.size() && i < j.type.size(); ++i)
                    out += fmt::format("{}{:.6f}", i ? ", " : "", user_units(j.type[i], d.values[i]));
                out += ")\n";
            } else {
                out += " free " + matrix(d.free_transform) + "\n";
            }
        }
    }
    for (size_t li = 0; li < view.light_count(); ++li) {
        const LightView l = view.light(li);
        const Imath::V3d &p = l.position(), &c = l.color(), &a = l.ambient();
        out += fmt::format("light {}.{} at ({:.6f}, {:.6f}, {:.6f}) color ({:g}, {:g}, {:g}) ambient ({:g}, {:g}, {:g})\n",
                           l.figure_name(), l.segment_name(), clean(p.x), clean(p.y), clean(p.z), c.x, c.y, c.z, a.x,
                           a.y, a.z);
    }
    for (size_t ci = 0; ci < view.camera_count(); ++ci) {
        const CameraView c = view.camera(ci);
        out += fmt::format("camera {} fov {:.6f} vrpd {:.6f} {}\n", c.name(), clean(c.fov() / kDegree), clean(c.vrpd()),
                           matrix(c.global()));
    }
    return out;
}

}  // namespace peabody
