#include "core/scene.h"

namespace peabody {

std::string SiteRef::str() const { return join_dotted(path); }

Material material_of(const Attribute& a) {
    // Defaults (docs/language.md): rgb white; diffuse 0.8 x rgb; ambient a
    // quarter of the diffuse colour, so an attribute that gives only a
    // diffuse colour keeps its hue in shadow; no specular.
    Material m;
    Imath::V3d rgb = a.rgb.value_or(Imath::V3d(1, 1, 1));
    if (a.diffuse)
        m.diffuse = *a.diffuse;
    else
        m.diffuse = a.diffuse_scalar.value_or(0.8) * rgb;
    if (a.ambient)
        m.ambient = *a.ambient;
    else if (a.ambient_scalar)
        m.ambient = *a.ambient_scalar * rgb;
    else
        m.ambient = 0.25 * m.diffuse;
    if (a.specular)
        m.specular = *a.specular;
    else
        m.specular = a.specular_scalar.value_or(0.0) * Imath::V3d(1, 1, 1);
    m.glossiness = a.glossiness.value_or(20.0);
    return m;
}

Site* Segment::find_site(const std::string& n) {
    auto it = site_index.find(n);
    return it == site_index.end() ? nullptr : &sites[it->second];
}
const Site* Segment::find_site(const std::string& n) const {
    auto it = site_index.find(n);
    return it == site_index.end() ? nullptr : &sites[it->second];
}
Site& Segment::site(const std::string& n, SourceLoc at) {
    if (Site* s = find_site(n)) return *s;
    site_index.emplace(n, sites.size());
    sites.push_back(Site{n, at, Transform()});
    return sites.back();
}

Transform joint_transform(const std::vector<JointPrimitive>& type, const std::vector<double>& values) {
    // The primitives pair with the values in order and multiply left to right:
    // R(z)*R(y)*R(x) with (90,45,30) is Rz(90)*Ry(45)*Rx(30) (docs/conventions.md "Joints").
    Transform j;
    for (size_t i = 0; i < type.size(); ++i) {
        double v = i < values.size() ? values[i] : 0.0;
        const JointPrimitive& p = type[i];
        Transform m;
        if (p.translation) {
            double d[3] = {0, 0, 0};
            d[p.axis] = p.sign * v;
            m = translate(d[0], d[1], d[2]);
        } else {
            m = rotate_axis(p.axis, p.sign, v);
        }
        j = j * m;
    }
    return j;
}

Transform Joint::transform() const { return has_type ? joint_transform(type, values) : free_transform; }

Segment* Figure::find_segment(const std::string& n) {
    auto it = segment_index.find(n);
    return it == segment_index.end() ? nullptr : &segments[it->second];
}
const Segment* Figure::find_segment(const std::string& n) const {
    auto it = segment_index.find(n);
    return it == segment_index.end() ? nullptr : &segments[it->second];
}
Segment& Figure::segment(const std::string& n, SourceLoc at) {
    if (Segment* s = find_segment(n)) return *s;
    segment_index.emplace(n, segments.size());
    segments.emplace_back();
    segments.back().name = n;
    segments.back().loc = at;
    return segments.back();
}
Joint* Figure::find_joint(const std::string& n) {
    auto it = joint_index.find(n);
    return it == joint_index.end() ? nullptr : &joints[it->second];
}
Joint& Figure::joint(const std::string& n, SourceLoc at) {
    if (Joint* j = find_joint(n)) return *j;
    joint_index.emplace(n, joints.size());
    joints.emplace_back();
    joints.back().name = n;
    joints.back().loc = at;
    return joints.back();
}

Figure* Scene::find_figure(const std::string& n) {
    auto it = figure_index.find(n);
    return it == figure_index.end() ? nullptr : &figures[it->second];
}
const Figure* Scene::find_figure(const std::string& n) const {
    auto it = figure_index.find(n);
    return it == figure_index.end() ? nullptr : &figures[it->second];
}
Camera* Scene::find_camera(const std::string& n) {
    for (Camera& c : cameras)
        if (c.name == n) return &c;
    return nullptr;
}
const Camera* Scene::find_camera(const std::string& n) const {
    for (const Camera& c : cameras)
        if (c.name == n) return &c;
    return nullptr;
}
Figure& Scene::figure(const std::string& n, SourceLoc at) {
    if (Figure* f = find_figure(n)) return *f;
    figure_index.emplace(n, figures.size());
    figures.emplace_back();
    figures.back().name = n;
    figures.back().loc = at;
    return figures.back();
}

}  // namespace peabody
