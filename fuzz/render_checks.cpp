#include "render_checks.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <utility>

#include "core/face_outline.h"
#include "fuzz_support.h"
#include "render/renderer.h"

namespace peabody::fuzz {

namespace {

// Below this every product and sum of the shading formula stays far from
// float's largest value (3.4e38), so nothing may overflow to infinity.
constexpr double kBoundedColour = 1e30;

bool unit(const Imath::V3f& n) {
    return std::isfinite(n.x) && std::isfinite(n.y) && std::isfinite(n.z) && std::abs(n.length() - 1.0f) <= 1e-5f;
}

bool within_extent(const Imath::Box3d& b) {
    auto in = [](const Imath::V3d& p) {
        return std::abs(p.x) <= kMaxCoordinate && std::abs(p.y) <= kMaxCoordinate && std::abs(p.z) <= kMaxCoordinate;
    };
    return !b.isEmpty() && in(b.min) && in(b.max);
}

double max_abs(const Imath::V3d& c) { return std::max({std::abs(c.x), std::abs(c.y), std::abs(c.z)}); }
bool non_negative(const Imath::V3d& c) { return c.x >= 0 && c.y >= 0 && c.z >= 0; }

// The renderer's float material is the segment's, rounded once.
bool same_material(const ShadingMaterial& a, const Material& m) {
    const ShadingMaterial b = shading_material(m);
    for (int c = 0; c < 3; ++c)
        if (a.ambient[c] != b.ambient[c] || a.diffuse[c] != b.diffuse[c] || a.specular[c] != b.specular[c]) return false;
    return a.glossiness == b.glossiness;
}

std::string at_pixel(const Film& film, size_t p) {
    return "pixel (" + std::to_string(p % film.width) + ", " + std::to_string(p / film.width) + ")";
}

}  // namespace

void check_render_mesh(const RenderMesh& mesh, const Psurf& psurf) {
    const size_t nodes = psurf.nodes.size(), faces = psurf.face_count(), triangles = mesh.triangle_count();
    // The psurf's nodes, then the points where faces that cross themselves
    // are cut (render/render_mesh.h).
    PEABODY_FUZZ_CHECK(mesh.positions.size() % 3 == 1, "Embree reads vertex buffers 16 bytes at a time");
    const size_t vertices = mesh.positions.size() / 3;
    PEABODY_FUZZ_CHECK(vertices >= nodes);
    for (size_t i = 0; i < nodes; ++i)
        for (int c = 0; c < 3; ++c)
            PEABODY_FUZZ_CHECK(mesh.positions[3 * i + c] == static_cast<float>(psurf.nodes[i][c]));
    PEABODY_FUZZ_CHECK(mesh.indices.size() == 3 * triangles);
    PEABODY_FUZZ_CHECK(mesh.triangle_attribute.size() == triangles);
    PEABODY_FUZZ_CHECK(mesh.triangle_normal.size() == triangles);
    PEABODY_FUZZ_CHECK(mesh.corner_normal.size() == 3 * triangles);
    if (psurf.node_colors.empty()) {
        PEABODY_FUZZ_CHECK(mesh.node_color.empty());
    } else {
        PEABODY_FUZZ_CHECK(mesh.node_color.size() == vertices, "a colour per vertex");
        PEABODY_FUZZ_CHECK(std::equal(psurf.node_colors.begin(), psurf.node_colors.end(), mesh.node_color.begin()));
    }
    PEABODY_FUZZ_CHECK(triangles > 0 || mesh.bounds.isEmpty(), "bounds without a rendered triangle");

    // Whether each face crosses itself, as the renderer decides it: only
    // those may have corners off their nodes, and only the others are bound
    // to n - 2 triangles.
    std::vector<signed char> crosses(faces, -1);
    auto crosses_itself = [&](uint32_t f) {
        if (crosses[f] < 0) {
            std::vector<Imath::V3d> polygon;
            for (uint32_t k = psurf.face_start[f]; k < psurf.face_start[f + 1]; ++k)
                polygon.push_back(psurf.nodes[psurf.face_vertices[k]]);
            crosses[f] = outline_crossings(project_to_plane(polygon, newell_normal(polygon))).empty() ? 0 : 1;
        }
        return crosses[f] == 1;
    };
    std::vector<uint32_t> per_face(faces, 0);
    for (size_t t = 0; t < triangles; ++t) {
        const uint32_t f = mesh.triangle_face[t];
        const std::string where = "triangle " + std::to_string(t) + " of face " + std::to_string(f + 1);
        PEABODY_FUZZ_CHECK(f < faces, where);
        PEABODY_FUZZ_CHECK(!psurf.face_degenerate(f), where + ": faces of one or two vertices are not rendered");
        ++per_face[f];
        PEABODY_FUZZ_CHECK(mesh.triangle_attribute[t] == psurf.face_attribute[f], where);
        const auto first = psurf.face_vertices.begin() + psurf.face_start[f];
        const auto last = psurf.face_vertices.begin() + psurf.face_start[f + 1];
        Imath::Box3d face_box;
        for (auto it = first; it != last; ++it) face_box.extendBy(psurf.nodes[*it]);
        for (int k = 0; k < 3; ++k) {
            const uint32_t v = mesh.indices[3 * t + k];
            PEABODY_FUZZ_CHECK(v < vertices, where + ": vertex index " + std::to_string(v));
            if (v < nodes) {
                PEABODY_FUZZ_CHECK(std::find(first, last, v) != last,
                                   where + ": node " + std::to_string(v + 1) + " is not a vertex of the face");
                PEABODY_FUZZ_CHECK(mesh.bounds.intersects(psurf.nodes[v]), where + ": a node outside the bounds");
                continue;
            }
            PEABODY_FUZZ_CHECK(crosses_itself(f), where + ": a corner off the nodes of a face that does not cross itself");
            // A cut point lies on the face's edges, so inside the box of its
            // nodes (up to the float it is stored in).
            const Imath::V3d at(mesh.positions[3 * v], mesh.positions[3 * v + 1], mesh.positions[3 * v + 2]);
            const Imath::V3d slack = Imath::V3d(1, 1, 1) * (1e-6 * std::max(1.0, max_abs(face_box.max) + max_abs(face_box.min)));
            PEABODY_FUZZ_CHECK(Imath::Box3d(face_box.min - slack, face_box.max + slack).intersects(at),
                               where + ": a cut point outside its face");
        }
    }
    for (size_t f = 0; f < faces; ++f)
        if (per_face[f] > 0 && !crosses_itself(static_cast<uint32_t>(f)))
            PEABODY_FUZZ_CHECK(per_face[f] + 2 <= psurf.face_size(f),
                               "face " + std::to_string(f + 1) + " of " + std::to_string(psurf.face_size(f)) +
                                   " vertices split into " + std::to_string(per_face[f]) + " triangles");

    // Beyond the extent a render is refused, and coordinates that far out
    // may overflow Newell's products: normals are promised where they are used.
    if (!within_extent(mesh.bounds)) return;
    for (size_t t = 0; t < triangles; ++t) {
        const std::string where = "triangle " + std::to_string(t) + " of face " + std::to_string(mesh.triangle_face[t] + 1);
        PEABODY_FUZZ_CHECK(unit(mesh.triangle_normal[t]), where + ": the face normal is not a unit vector");
        for (int k = 0; k < 3; ++k)
            PEABODY_FUZZ_CHECK(unit(mesh.corner_normal[3 * t + k]), where + ": a corner normal is not a unit vector");
    }
}

void check_embree_scene(const EmbreeScene& embree, const PoseView& view) {
    const auto& instances = embree.instances();
    const auto& meshes = embree.meshes();
    std::set<const Psurf*> distinct;
    for (const Figure& f : view.scene().figures)
        for (const Segment& s : f.segments)
            if (s.psurf) distinct.insert(s.psurf.get());
    PEABODY_FUZZ_CHECK(meshes.size() == distinct.size(), "one mesh per distinct psurf");

    std::map<uint32_t, const Psurf*> psurf_of_mesh;
    size_t i = 0;
    uint32_t id = 1;
    for (size_t f = 0; f < view.figure_count(); ++f) {
        const FigureView figure = view.figure(f);
        for (size_t s = 0; s < figure.segment_count(); ++s, ++id) {
            const SegmentView segment = figure.segment(s);
            const Segment& seg = segment.description();
            PEABODY_FUZZ_CHECK(segment.id() + 1 == id, "segment ids figure by figure, in order");
            const bool instanced = i < instances.size() && instances[i].figure == f && instances[i].segment == s;
            if (!instanced) continue;
            const RenderInstance& inst = instances[i++];
            const std::string where = "the instance of " + figure.name() + "." + seg.name;
            PEABODY_FUZZ_CHECK(seg.psurf, where + " has no psurf");
            PEABODY_FUZZ_CHECK(inst.segment_id == id, where);
            PEABODY_FUZZ_CHECK(inst.mesh < meshes.size(), where);
            PEABODY_FUZZ_CHECK(meshes[inst.mesh].triangle_count() > 0, where + ": a mesh without triangles");
            auto [it, added] = psurf_of_mesh.emplace(inst.mesh, seg.psurf.get());
            PEABODY_FUZZ_CHECK(it->second == seg.psurf.get(), where + ": two psurfs share a mesh");
            if (added) check_render_mesh(meshes[inst.mesh], *seg.psurf);
            PEABODY_FUZZ_CHECK(inst.object_to_world == segment.global(), where + " is not where its segment is posed");
            PEABODY_FUZZ_CHECK(inst.material_count == seg.materials.size(), where);
            PEABODY_FUZZ_CHECK(inst.material_base + inst.material_count <= embree.materials().size(), where);
            for (uint32_t m = 0; m < inst.material_count; ++m)
                PEABODY_FUZZ_CHECK(same_material(embree.materials()[inst.material(m)], seg.materials[m]), where);
        }
    }
    PEABODY_FUZZ_CHECK(i == instances.size(), "instances out of scene order");
    // So every segment whose psurf gives triangles has an instance: a mesh
    // that nothing instances has none.
    for (size_t m = 0; m < meshes.size(); ++m)
        if (!psurf_of_mesh.count(static_cast<uint32_t>(m)))
            PEABODY_FUZZ_CHECK(meshes[m].triangle_count() == 0, "a mesh with triangles that no segment instances");

    const auto& lights = embree.lights();
    PEABODY_FUZZ_CHECK(lights.size() == view.light_count(), "one light per light of the pose");
    std::set<std::string> names;
    for (size_t l = 0; l < lights.size(); ++l) {
        const LightView light = view.light(l);
        PEABODY_FUZZ_CHECK(names.insert(lights[l].name).second, "two lights share the layer " + lights[l].name);
        PEABODY_FUZZ_CHECK(lights[l].position == light.position(), lights[l].name);
        PEABODY_FUZZ_CHECK(lights[l].color == light.color(), lights[l].name);
        PEABODY_FUZZ_CHECK(lights[l].ambient == light.ambient(), lights[l].name);
        const int inst = lights[l].instance;
        PEABODY_FUZZ_CHECK(inst >= -1 && inst < static_cast<int>(instances.size()), lights[l].name);
        if (inst >= 0) {
            const RenderInstance& own = instances[inst];
            const Figure& figure = view.scene().figures[own.figure];
            PEABODY_FUZZ_CHECK(figure.name == light.figure_name() &&
                                   figure.segments[own.segment].name == light.segment_name(),
                               lights[l].name + ": the instance of another segment");
        }
    }
}

ColourRange colour_range(const EmbreeScene& embree, const std::vector<RenderLight>& lights, Falloff falloff) {
    ColourRange range;
    double ka = 0, kd = 0, ks = 0, node = 0;
    auto take = [&](const Imath::V3d& c, double& largest) {
        largest = std::max(largest, max_abs(c));
        range.non_negative = range.non_negative && non_negative(c);
    };
    // Entry 0 is the default material, which faces whose attribute index the
    // segment lacks get.
    for (const ShadingMaterial& m : embree.materials()) {
        take(Imath::V3d(m.ambient[0], m.ambient[1], m.ambient[2]), ka);
        take(Imath::V3d(m.diffuse[0], m.diffuse[1], m.diffuse[2]), kd);
        take(Imath::V3d(m.specular[0], m.specular[1], m.specular[2]), ks);
    }
    for (const RenderInstance& inst : embree.instances())
        for (const Imath::V3f& c : embree.meshes()[inst.mesh].node_color) take(Imath::V3d(c), node);
    double colour = 0, ambient = 0;
    for (const RenderLight& l : lights) {
        colour += max_abs(l.color);
        ambient += max_abs(l.ambient);
        range.non_negative = range.non_negative && non_negative(l.color) && non_negative(l.ambient);
    }
    // The inverse-square scale is largest at its clamped distance.
    const double scale = falloff_scale(falloff, 0);
    // N.L and R.V of unit vectors are at most 1 (to rounding, in the margin).
    range.bound = (colour * (kd + ks) * scale + ka * ambient + node) * (1 + 1e-6);
    range.albedo_bound = std::max(kd, node);
    return range;
}

void check_film(const Film& film, const EmbreeScene& embree, const std::vector<RenderLight>& lights, int spp,
                const ColourRange& range) {
    const size_t n = film.pixels(), l_count = lights.size();
    PEABODY_FUZZ_CHECK(film.light_names.size() == l_count);
    for (size_t l = 0; l < l_count; ++l) PEABODY_FUZZ_CHECK(film.light_names[l] == lights[l].name);
    PEABODY_FUZZ_CHECK(film.rgba.size() == 4 * n && film.z.size() == n && film.normal.size() == 3 * n &&
                       film.albedo.size() == 3 * n && film.segment_id.size() == n && film.figure_id.size() == n &&
                       film.ambient.size() == 3 * n && film.unlit.size() == 3 * n &&
                       film.lights.size() == 3 * n * l_count);

    std::set<std::pair<float, float>> ids;  // (segment_id, figure_id) of every instance
    bool node_colored = false, lit = false;
    for (const RenderInstance& inst : embree.instances()) {
        ids.insert({static_cast<float>(inst.segment_id), static_cast<float>(inst.figure + 1)});
        (embree.meshes()[inst.mesh].node_colored() ? node_colored : lit) = true;
    }
    const bool bounded = range.bound < kBoundedColour;
    const bool albedo_bounded = range.albedo_bound < kBoundedColour;

    for (size_t p = 0; p < n; ++p) {
        const std::string where = at_pixel(film, p);
        const float alpha = film.rgba[4 * p + 3];
        PEABODY_FUZZ_CHECK(alpha >= 0 && alpha <= 1, where + ": alpha " + std::to_string(alpha));
        const float samples = alpha * static_cast<float>(spp);
        PEABODY_FUZZ_CHECK(samples == std::round(samples), where + ": alpha is not a fraction of the samples");

        // Every colour channel of the pixel: beauty, ambient, unlit, each light.
        std::vector<float> colours{film.rgba[4 * p], film.rgba[4 * p + 1], film.rgba[4 * p + 2]};
        for (const std::vector<float>* layer : {&film.ambient, &film.unlit})
            colours.insert(colours.end(), layer->begin() + 3 * p, layer->begin() + 3 * p + 3);
        colours.insert(colours.end(), film.lights.begin() + 3 * p * l_count, film.lights.begin() + 3 * (p + 1) * l_count);
        for (float c : colours) {
            if (bounded) PEABODY_FUZZ_CHECK(std::isfinite(c), where + ": a colour that is not finite");
            if (range.non_negative) PEABODY_FUZZ_CHECK(c >= 0, where + ": a negative colour, " + std::to_string(c));
            if (alpha == 0) PEABODY_FUZZ_CHECK(c == 0, where + ": colour where nothing was hit");
        }
        const Imath::V3f albedo(film.albedo[3 * p], film.albedo[3 * p + 1], film.albedo[3 * p + 2]);
        for (int c = 0; c < 3; ++c) {
            if (albedo_bounded) PEABODY_FUZZ_CHECK(std::isfinite(albedo[c]), where + ": an albedo that is not finite");
            if (range.non_negative) PEABODY_FUZZ_CHECK(albedo[c] >= 0, where + ": a negative albedo");
        }
        const Imath::V3f normal(film.normal[3 * p], film.normal[3 * p + 1], film.normal[3 * p + 2]);
        PEABODY_FUZZ_CHECK(std::isfinite(normal.x) && std::isfinite(normal.y) && std::isfinite(normal.z),
                           where + ": a normal that is not finite");
        // The average of unit normals over the samples, missed ones counting 0.
        PEABODY_FUZZ_CHECK(normal.length() <= alpha * (1 + 1e-5f) + 1e-6f,
                           where + ": a normal longer than the coverage, " + std::to_string(normal.length()));
        if (alpha == 0)
            PEABODY_FUZZ_CHECK(albedo == Imath::V3f(0, 0, 0) && normal == Imath::V3f(0, 0, 0),
                               where + ": albedo or normal where nothing was hit");

        // Z and ids come from the sample nearest the pixel centre.
        const float z = film.z[p], segment = film.segment_id[p], figure = film.figure_id[p];
        if (segment == 0) {
            PEABODY_FUZZ_CHECK(figure == 0, where + ": a figure id without a segment id");
            PEABODY_FUZZ_CHECK(z == std::numeric_limits<float>::infinity(), where + ": a depth where nothing was hit");
        } else {
            PEABODY_FUZZ_CHECK(ids.count({segment, figure}), where + ": ids of no instance");
            PEABODY_FUZZ_CHECK(std::isfinite(z), where + ": a hit without a finite depth, " + std::to_string(z));
            PEABODY_FUZZ_CHECK(alpha > 0, where + ": ids where nothing was hit");
        }

        if (!bounded) continue;
        // docs/relight.md: beauty = ambient + unlit + the light layers. Each
        // stored value is a double rounded once to float (relative error
        // 2^-24, or half a subnormal step); the sums in double add far less.
        for (int c = 0; c < 3; ++c) {
            const double beauty = film.rgba[4 * p + c];
            double sum = double(film.ambient[3 * p + c]) + film.unlit[3 * p + c];
            double magnitude = std::abs(beauty) + std::abs(film.ambient[3 * p + c]) + std::abs(film.unlit[3 * p + c]);
            for (size_t l = 0; l < l_count; ++l) {
                const double v = film.lights[3 * (p * l_count + l) + c];
                sum += v;
                magnitude += std::abs(v);
            }
            const double tolerance = std::ldexp(magnitude, -23) + (l_count + 3) * std::ldexp(1.0, -149);
            PEABODY_FUZZ_CHECK(std::abs(beauty - sum) <= tolerance,
                               where + ": beauty " + std::to_string(beauty) + " but its layers add up to " +
                                   std::to_string(sum));
            if (!node_colored)
                PEABODY_FUZZ_CHECK(film.unlit[3 * p + c] == 0, where + ": unlit without a node-coloured psurf");
            if (!lit) {
                PEABODY_FUZZ_CHECK(film.ambient[3 * p + c] == 0, where + ": ambient on node-coloured psurfs only");
                for (size_t l = 0; l < l_count; ++l)
                    PEABODY_FUZZ_CHECK(film.lights[3 * (p * l_count + l) + c] == 0,
                                       where + ": light on node-coloured psurfs only");
            }
        }
    }
}

}  // namespace peabody::fuzz
