// Completing a scene after every file is read: binding names to constructs,
// checking joints, choosing roots, planning the order figures are posed in,
// and loading each distinct psurf once.
#include <algorithm>
#include <cmath>
#include <deque>
#include <map>

#include <fmt/format.h>

#include "core/evaluate.h"
#include "core/joint_loops.h"
#include "core/loader.h"
#include "core/psurf_file.h"
#include "core/suggest.h"

namespace peabody {

namespace {

struct SiteIndex {
    int segment = -1, site = -1;
};

class Resolver {
public:
    Resolver(Scene& scene, const LoadOptions& options, SourceManager& sources, DiagnosticSink& sink)
        : scene_(scene), options_(options), files_(options.files ? *options.files : disk_), sources_(sources), sink_(sink) {}

    void run() {
        for (Figure& f : scene_.figures) {
            for (Joint& j : f.joints) resolve_joint(f, j);
            resolve_root(f);
            plan_posing(f);
            for (Segment& s : f.segments) {
                resolve_attributes(f, s);
                resolve_psurf(s);
                if (s.path) resolve_path(f, s);
            }
        }
    }

private:
    // A site named relative to figure f: [segment, site] or [figure, segment, site].
    std::optional<SiteIndex> find_site(const Figure& f, const SiteRef& ref, const std::string& what) {
        const auto& p = ref.path;
        if (p.size() == 2 && p[0] == "world") {
            sink_.error(ref.loc, fmt::format("{} cannot use world.base; place the figure with its location instead", what));
            return std::nullopt;
        }
        if (p.size() != 2 && p.size() != 3) {
            sink_.error(ref.loc, fmt::format("{} names site '{}'; a site is named SEGMENT.SITE (or FIGURE.SEGMENT.SITE)",
                                             what, ref.str()));
            return std::nullopt;
        }
        if (p.size() == 3 && p[0] != f.name) {
            sink_.error(ref.loc, fmt::format("{} of figure '{}' names a site of figure '{}'; joints and roots stay within one figure",
                                             what, f.name, p[0]));
            return std::nullopt;
        }
        const std::string& seg_name = p[p.size() - 2];
        const std::string& site_name = p.back();
        auto seg = f.segment_index.find(seg_name);
        if (seg == f.segment_index.end()) {
            sink_.error(ref.loc, fmt::format("{} names a site of unknown segment '{}' in figure '{}'{}", what, seg_name,
                                             f.name, did_you_mean_name(seg_name, f.segments)));
            return std::nullopt;
        }
        const Segment& s = f.segments[seg->second];
        auto site = s.site_index.find(site_name);
        if (site == s.site_index.end()) {
            sink_.error(ref.loc, fmt::format("{} names unknown site '{}' of segment '{}'{}", what, site_name, seg_name,
                                             did_you_mean_name(site_name, s.sites)));
            return std::nullopt;
        }
        return SiteIndex{static_cast<int>(seg->second), static_cast<int>(site->second)};
    }

    void resolve_joint(Figure& f, Joint& j) {
        std::string what = fmt::format("joint '{}'", j.name);
        if (!j.connected) {
            // Often a misspelt joint name (in a posture file, say) created it.
            std::vector<std::string_view> names;
            for (const Joint& other : f.joints)
                if (other.connected) names.push_back(other.name);
            sink_.error(j.loc, fmt::format("{} has no 'connect' statement{}", what, did_you_mean(j.name, names)));
            return;
        }
        auto from = find_site(f, j.from, what);
        auto to = find_site(f, j.to, what);
        if (!from || !to) return;
        if (from->segment == to->segment) {
            sink_.error(j.to.loc, fmt::format("{} connects two sites of the same segment '{}'; a joint connects sites on "
                                              "two different segments",
                                              what, f.segments[static_cast<size_t>(from->segment)].name));
            return;
        }
        j.from_segment = from->segment;
        j.from_site = from->site;
        j.to_segment = to->segment;
        j.to_site = to->site;
        try {
            // A type from a parameter without a value: nothing to check the
            // displacement and limits against, so they are not.
            if (!j.type_unbound) resolve_joint_values(j, what);
        } catch (const EvalError& e) {
            // Reported; the joint still connects its segments (at zero), so
            // the figure is not also reported as falling apart.
            sink_.error(e.loc, e.message);
            j.values.assign(j.type.size(), 0.0);
            j.free_transform = Transform();
        }
        j.valid = true;
    }

    static double dof_value(const JointPrimitive& p, const Value& v) {
        return p.translation ? to_distance(v) : to_angle(v);
    }

    static std::string dof_text(const JointPrimitive& p, double v) {
        return p.translation ? fmt::format("{:g}cm", v) : fmt::format("{:g}deg", v / kDegree);
    }

    void resolve_joint_values(Joint& j, const std::string& what) {
        if (!j.has_type) {
            // No type: the displacement is an arbitrary transform (A.3.5).
            if (j.displacement) {
                if (j.displacement->kind != ValueKind::Matrix)
                    throw EvalError{j.displacement->loc,
                                    fmt::format("{} has no type, so its displacement is a transform, not {}", what,
                                                value_phrase(*j.displacement))};
                j.free_transform = j.displacement->matrix;
            }
            for (const auto* limit : {&j.ulimit, &j.llimit})
                if (*limit)
                    sink_.warning((*limit)->loc, fmt::format("{} has no type; its limits are ignored", what));
            return;
        }
        size_t dof = j.type.size();
        j.values.assign(dof, 0.0);
        if (j.displacement) {
            if (j.displacement->kind == ValueKind::Matrix)
                throw EvalError{j.displacement->loc,
                                fmt::format("{} has type {}, so its displacement is a vector of {} value{}, not a transform",
                                            what, format_joint_type(j.type), dof, dof == 1 ? "" : "s")};
            std::vector<Value> items = to_list(*j.displacement);
            if (items.size() != dof)
                throw EvalError{j.displacement->loc,
                                fmt::format("{} has {} degree{} of freedom ({}), but its displacement has {} value{}", what,
                                            dof, dof == 1 ? "" : "s", format_joint_type(j.type), items.size(),
                                            items.size() == 1 ? "" : "s")};
            for (size_t i = 0; i < dof; ++i) j.values[i] = dof_value(j.type[i], items[i]);
        }
        auto limits = [&](const std::optional<Value>& given, const char* name, std::vector<std::optional<double>>& out) {
            out.assign(dof, std::nullopt);
            if (!given) return;
            std::vector<Value> items = to_list(*given);
            if (items.size() != dof)
                sink_.warning(given->loc, fmt::format("{} of {} has {} value{} for {} degree{} of freedom; {}", name, what,
                                                      items.size(), items.size() == 1 ? "" : "s", dof, dof == 1 ? "" : "s",
                                                      items.size() < dof ? "the missing limits are unbounded"
                                                                         : "the extra values are ignored"));
            for (size_t i = 0; i < dof && i < items.size(); ++i) out[i] = dof_value(j.type[i], items[i]);
        };
        limits(j.ulimit, "ulimit", j.upper);
        limits(j.llimit, "llimit", j.lower);
        // Outside its limits is reported, never clamped: the file says what it says.
        SourceLoc at = j.displacement ? j.displacement->loc : j.loc;
        for (size_t i = 0; i < dof; ++i) {
            const double eps = 1e-9;
            if (j.upper[i] && j.values[i] > *j.upper[i] + eps)
                sink_.warning(at, fmt::format("{}: displacement {} of degree of freedom {} is above its upper limit {}", what,
                                              dof_text(j.type[i], j.values[i]), i + 1, dof_text(j.type[i], *j.upper[i])));
            if (j.lower[i] && j.values[i] < *j.lower[i] - eps)
                sink_.warning(at, fmt::format("{}: displacement {} of degree of freedom {} is below its lower limit {}", what,
                                              dof_text(j.type[i], j.values[i]), i + 1, dof_text(j.type[i], *j.lower[i])));
        }
    }

    void resolve_root(Figure& f) {
        if (f.root) {
            std::string what = fmt::format("the root of figure '{}'", f.name);
            if (auto site = find_site(f, *f.root, what)) {
                f.root_segment = site->segment;
                f.root_site = site->site;
            }
            return;
        }
        // No root given: the first site of the first segment (docs/language.md).
        if (f.segments.empty()) return;
        f.root_segment = 0;
        f.root_site = f.segments[0].sites.empty() ? -1 : 0;
    }

    void plan_posing(Figure& f) {
        size_t n = f.segments.size();
        f.reachable.assign(n, 0);
        f.plan.clear();
        if (n == 0) return;
        // The joints that close loops are reported and left out: the rest
        // is a forest, posed tree by tree.
        const std::vector<uint8_t> closes_loop = find_joint_loops(f, sink_);
        std::vector<std::vector<int>> joints_of(n);
        for (size_t j = 0; j < f.joints.size(); ++j) {
            const Joint& joint = f.joints[j];
            if (!joint.valid || closes_loop[j]) continue;
            joints_of[static_cast<size_t>(joint.from_segment)].push_back(static_cast<int>(j));
            joints_of[static_cast<size_t>(joint.to_segment)].push_back(static_cast<int>(j));
        }
        std::vector<uint8_t> visited(n, 0), used(f.joints.size(), 0);
        // Breadth first from the root, then from each segment still unplaced.
        auto walk = [&](int start) {
            visited[static_cast<size_t>(start)] = 1;
            f.plan.push_back(PoseStep{-1, true, start});
            std::deque<int> queue{start};
            while (!queue.empty()) {
                int cur = queue.front();
                queue.pop_front();
                for (int j : joints_of[static_cast<size_t>(cur)]) {
                    if (used[static_cast<size_t>(j)]) continue;
                    used[static_cast<size_t>(j)] = 1;
                    const Joint& joint = f.joints[static_cast<size_t>(j)];
                    bool forward = joint.from_segment == cur;
                    int other = forward ? joint.to_segment : joint.from_segment;
                    if (visited[static_cast<size_t>(other)]) continue;  // not in a forest; kept for safety
                    visited[static_cast<size_t>(other)] = 1;
                    f.plan.push_back(PoseStep{j, forward, other});
                    queue.push_back(other);
                }
            }
        };
        int root = f.root_segment >= 0 ? f.root_segment : 0;
        walk(root);
        for (size_t s = 0; s < n; ++s) f.reachable[s] = visited[s];
        for (size_t s = 0; s < n; ++s) {
            if (visited[s]) continue;
            size_t before = f.plan.size();
            walk(static_cast<int>(s));
            std::string names;
            for (size_t k = before; k < f.plan.size(); ++k)
                names += (names.empty() ? "'" : ", '") + f.segments[static_cast<size_t>(f.plan[k].segment)].name + "'";
            std::string root_name = f.root_segment >= 0 ? f.segments[static_cast<size_t>(root)].name : std::string("?");
            sink_.warning(f.segments[s].loc,
                          fmt::format("segment{} {} of figure '{}' {} not connected by joints to the root segment '{}'; "
                                      "placed at the figure's location",
                                      f.plan.size() - before == 1 ? "" : "s", names, f.name,
                                      f.plan.size() - before == 1 ? "is" : "are", root_name));
        }
    }

    const Attribute* find_attribute(const Figure& f, const Segment& s, const std::string& name) const {
        for (const std::vector<Attribute>* list : std::initializer_list<const std::vector<Attribute>*>{&s.attributes, &f.attributes, &scene_.attributes})
            for (const Attribute& a : *list)
                if (a.name == name) return &a;
        return nullptr;
    }

    void resolve_attributes(const Figure& f, Segment& s) {
        s.materials.clear();
        for (const NamedRef& n : s.attribute_names) {
            if (const Attribute* found = find_attribute(f, s, n.name)) {
                s.materials.push_back(material_of(*found));
            } else {
                std::vector<std::string_view> names;
                for (const std::vector<Attribute>* list :
                     std::initializer_list<const std::vector<Attribute>*>{&s.attributes, &f.attributes, &scene_.attributes})
                    for (const Attribute& a : *list) names.push_back(a.name);
                sink_.error(n.loc, fmt::format("unknown attribute '{}' (segment '{}' of figure '{}'){}", n.name, s.name,
                                               f.name, did_you_mean(n.name, names)));
                s.materials.push_back(Material{});
            }
        }
    }

    void resolve_psurf(Segment& s) {
        if (s.psurf_file.empty()) return;
        std::vector<std::string> tried;
        std::optional<std::string> path = find_file(files_, s.psurf_file, s.psurf_dir, options_.search, &tried);
        if (!path && s.psurf_file.size() > 4 && s.psurf_file.ends_with(".pss")) {
            // Only the binary form may have been shipped (A.4.6).
            std::string bps = s.psurf_file.substr(0, s.psurf_file.size() - 4) + ".bps";
            path = find_file(files_, bps, s.psurf_dir, options_.search, &tried);
        }
        if (!path) {
            sink_.error(s.psurf_loc, not_found_message("psurf", s.psurf_file, tried));
            return;
        }
        s.psurf_path = *path;
        if (!options_.load_psurfs) return;
        // A psurf named by many segments is read once (A.3.9).
        std::string id = files_.identity(*path);
        auto cached = psurf_cache_.find(id);
        if (cached == psurf_cache_.end()) {
            PsurfSource source;
            std::shared_ptr<const Psurf> psurf =
                load_checked_psurf_file(*path, sources_, sink_, s.psurf_loc, options_.limits, &source);
            cached = psurf_cache_.emplace(id, CachedPsurf{psurf, source.path}).first;
            if (psurf) scene_.psurfs.push_back(PsurfEntry{source.path, psurf});
        }
        s.psurf = cached->second.psurf;
        if (!s.psurf) return;
        // The .bps beside a .pss may have been read in its place: the file
        // read is the one to name.
        s.psurf_path = cached->second.path;
        uint32_t used = s.psurf->attribute_count();
        size_t named = s.attribute_names.size();
        if (named > 0 && named != used)
            sink_.warning(s.attributes_loc,
                          fmt::format("segment '{}' names {} attribute{}, but its psurf '{}' uses {} attribute ind{}; {}",
                                      s.name, named, named == 1 ? "" : "s", s.psurf_path, used, used == 1 ? "ex" : "ices",
                                      named < used ? "faces beyond the list get the default material"
                                                   : "the extra attributes are unused"));
        else if (named == 0 && used > 1)
            sink_.warning(s.psurf_loc, fmt::format("psurf '{}' uses {} attribute indices, but segment '{}' names no "
                                                   "attributes; all faces get the default material",
                                                   s.psurf_path, used, s.name));
    }

    void resolve_path(const Figure& f, Segment& s) {
        Path& p = *s.path;
        auto site_of = [&](const SiteRef& ref) -> int {
            const auto& parts = ref.path;
            bool own = parts.size() == 1 || (parts.size() == 2 && parts[0] == s.name) ||
                       (parts.size() == 3 && parts[0] == f.name && parts[1] == s.name);
            if (!own) {
                sink_.error(ref.loc, fmt::format("path sites must be sites of segment '{}', not '{}'", s.name, ref.str()));
                return -1;
            }
            auto it = s.site_index.find(parts.back());
            if (it == s.site_index.end()) {
                sink_.error(ref.loc, fmt::format("path names unknown site '{}' of segment '{}'", parts.back(), s.name));
                return -1;
            }
            return static_cast<int>(it->second);
        };
        p.point_site = site_of(p.point);
        p.point_sites.clear();
        for (const PathPoint& pp : p.points) p.point_sites.push_back(site_of(pp.site));
    }

    Scene& scene_;
    const LoadOptions& options_;
    DiskFiles disk_;
    const FileProvider& files_;
    SourceManager& sources_;
    DiagnosticSink& sink_;
    struct CachedPsurf {
        std::shared_ptr<const Psurf> psurf;
        std::string path;  // the file read
    };
    std::map<std::string, CachedPsurf> psurf_cache_;
};

}  // namespace

void resolve_scene(Scene& scene, const LoadOptions& options, SourceManager& sources, DiagnosticSink& sink) {
    Resolver(scene, options, sources, sink).run();
    resolve_motions(scene, sink);
}

}  // namespace peabody
