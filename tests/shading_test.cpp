// Analytic checks of the renderer, no golden image needed: a surface of known
// attribute under a light of known colour has a known value at a known pixel
// (docs/conventions.md "Shading"). Scenes are built in memory; every
// expected value is worked out here by hand.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>

#include "core/posing.h"
#include "render/camera.h"
#include "render/embree_scene.h"
#include "render/renderer.h"

using namespace peabody;

namespace {

constexpr int kSize = 33;  // odd: the middle pixel's centre is the image centre
constexpr int kMid = kSize / 2;

std::shared_ptr<Psurf> polygon_psurf(const std::vector<Imath::V3d>& nodes, const std::vector<std::vector<uint32_t>>& faces,
                                     bool smooth = false) {
    auto p = std::make_shared<Psurf>();
    p->nodes = nodes;
    for (const auto& f : faces) {
        p->face_vertices.insert(p->face_vertices.end(), f.begin(), f.end());
        p->face_start.push_back(static_cast<uint32_t>(p->face_vertices.size()));
        p->face_attribute.push_back(0);
        p->face_smooth.push_back(smooth ? 1 : 0);
    }
    p->component_first_face = {0};
    return p;
}

// The square [-s, s]^2 in the plane y = h, facing +y (counter-clockwise seen
// from above), or -y when flipped.
std::shared_ptr<Psurf> square(double s, double h = 0, bool flipped = false) {
    std::vector<Imath::V3d> n{{-s, h, s}, {s, h, s}, {s, h, -s}, {-s, h, -s}};
    return polygon_psurf(n, {flipped ? std::vector<uint32_t>{3, 2, 1, 0} : std::vector<uint32_t>{0, 1, 2, 3}});
}

Material material(Imath::V3d ambient, Imath::V3d diffuse, Imath::V3d specular = {0, 0, 0}, double gloss = 20) {
    Material m;
    m.ambient = ambient;
    m.diffuse = diffuse;
    m.specular = specular;
    m.glossiness = gloss;
    return m;
}

// A scene built in memory: each figure one segment "seg", placed by the
// figure's location (no joints, so that is its global transform); a light
// on a segment of its own at the light's position, or on the segment of
// geometry already there. Posed through the renderer's own path.
struct SceneBuilder {
    Scene scene;
    void add(const std::string& figure, std::shared_ptr<const Psurf> psurf, const Material& m,
             const Imath::M44d& global = Imath::M44d()) {
        Segment& s = add_segment(figure, "seg", global);
        s.psurf = std::move(psurf);
        s.materials = {m};
    }
    void light(const std::string& figure, Imath::V3d position, Imath::V3d color, Imath::V3d ambient,
               const std::string& segment = "seg") {
        Segment* s = nullptr;
        for (Figure& f : scene.figures)
            if (f.name == figure && f.segments[0].name == segment) {
                EXPECT_EQ(f.location.translation(), position) << "a light is at the origin of its segment";
                s = &f.segments[0];
            }
        if (!s) s = &add_segment(figure, segment, translate(position.x, position.y, position.z));
        s->is_light = true;
        s->light_color = color;
        s->light_ambient = ambient;
    }
    Pose pose() const {
        Pose p(scene);
        pose_scene(scene, initial_state(scene), p);
        return p;
    }

private:
    Segment& add_segment(const std::string& figure, const std::string& segment, const Imath::M44d& global) {
        Figure& f = scene.figures.emplace_back();
        f.name = figure;
        f.location = global;
        Segment& s = f.segments.emplace_back();
        s.name = segment;
        return s;
    }
};

// Looking straight down at the origin from 100 cm above. The middle pixel's
// value is the mean over its samples, which spread 1.5 px about its centre
// with a sample mean a small fraction of a pixel off it; where the shading
// varies fast (a highlight, colours across the face) the tests narrow the
// view so that this footprint stays well below their tolerance.
RenderCamera top_camera(double fov_deg = 10) {
    RenderCamera cam;
    cam.camera_to_world = look_at({0, 100, 0}, {0, 0, 0});
    cam.fov = fov_deg * M_PI / 180;
    cam.width = kSize;
    cam.height = kSize;
    return cam;
}

Film render(const SceneBuilder& b, const RenderCamera& cam, int spp = 16, Falloff falloff = Falloff::None) {
    EmbreeScene scene(b.scene, b.pose());
    RenderSettings settings;
    settings.spp = spp;
    settings.falloff = falloff;
    return render_image(scene, scene.lights(), cam, settings);
}

Imath::V3d pixel(const Film& f, int x, int y) {
    const size_t p = static_cast<size_t>(y) * f.width + x;
    return Imath::V3d(f.rgba[4 * p], f.rgba[4 * p + 1], f.rgba[4 * p + 2]);
}
float alpha(const Film& f, int x, int y) { return f.rgba[4 * (static_cast<size_t>(y) * f.width + x) + 3]; }

::testing::AssertionResult near(const Imath::V3d& got, const Imath::V3d& want, double tol) {
    if ((got - want).length() <= tol) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << "got (" << got.x << ", " << got.y << ", " << got.z << "), want (" << want.x
                                         << ", " << want.y << ", " << want.z << ")";
}

// Film values are floats of sums made in double: a few float ulps.
constexpr double kFloat = 1e-6;

}  // namespace

TEST(Shading, DiffusePlusAmbientUnderALightStraightAbove) {
    SceneBuilder b;
    b.add("plane", square(50), material({0.1, 0.2, 0.3}, {0.6, 0.4, 0.2}));
    b.light("lamp", {0, 200, 0}, {1, 0.5, 0.25}, {0.5, 0.5, 0.5});
    const Film f = render(b, top_camera());
    // N.L = 1: color * kd + ka * ambient = (0.6, 0.2, 0.05) + (0.05, 0.1, 0.15).
    EXPECT_TRUE(near(pixel(f, kMid, kMid), {0.65, 0.3, 0.2}, 1e-5));
    EXPECT_FLOAT_EQ(alpha(f, kMid, kMid), 1.0f);
}

TEST(Shading, ABowTiesSmallLobeIsLitAsItsFront) {
    // The uneven bow tie (0,1) (4,0) (4,2) (0,0) in the plane y = 0 (point
    // (a, b) at x = a, z = -b, in units of 10 cm): its larger lobe turns
    // counter-clockwise seen from above, so the face faces +y, and no
    // triangle of its corners lies inside the smaller lobe (0,0) X (0,1),
    // X = (4/3, 2/3). That lobe, moved so that its centroid (4/9, 5/9) is
    // under the camera, must be drawn and lit as the face's front, exactly
    // as the square of DiffusePlusAmbientUnderALightStraightAbove is.
    std::vector<Imath::V3d> tie;
    for (auto [a, b] : {std::pair{0.0, 1.0}, std::pair{4.0, 0.0}, std::pair{4.0, 2.0}, std::pair{0.0, 0.0}})
        tie.emplace_back(10 * (a - 4.0 / 9), 0, -10 * (b - 5.0 / 9));
    SceneBuilder b;
    b.add("tie", polygon_psurf(tie, {{0, 1, 2, 3}}), material({0.1, 0.2, 0.3}, {0.6, 0.4, 0.2}));
    b.light("lamp", {0, 200, 0}, {1, 0.5, 0.25}, {0.5, 0.5, 0.5});
    const Film f = render(b, top_camera());
    EXPECT_TRUE(near(pixel(f, kMid, kMid), {0.65, 0.3, 0.2}, 1e-5));
    EXPECT_FLOAT_EQ(alpha(f, kMid, kMid), 1.0f);
    // Seen whole (a 40 degree view: 72.8 cm across 33 pixels), the face
    // covers what its outline winds around and nothing else: the two lobes,
    // 2/3 + 8/3 of 100 cm^2. Alpha summed over the image measures that area
    // (each sample is in or out; the filter's weights sum to one).
    const Film whole = render(b, top_camera(40), 64);
    double covered = 0;
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) covered += alpha(whole, x, y);
    const double pixel_side = 2 * 100 * std::tan(20 * M_PI / 180) / kSize;
    EXPECT_NEAR(covered * pixel_side * pixel_side, 1000.0 / 3, 1000.0 / 3 * 0.02);
}

TEST(Shading, LambertCosineAwayFromTheCentre) {
    SceneBuilder b;
    b.add("plane", square(50), material({0, 0, 0}, {1, 1, 1}));
    b.light("lamp", {100, 50, 0}, {1, 1, 1}, {0, 0, 0});
    const RenderCamera cam = top_camera();
    const Film f = render(b, cam);
    // At the origin L = (100, 50, 0) / |.|: N.L = 50 / sqrt(12500).
    EXPECT_NEAR(pixel(f, kMid, kMid).x, 50 / std::sqrt(12500.0), 1e-4);
    // Eight pixels to the right: the point the pixel centre's ray meets.
    const Imath::V3d d = cam.direction(kMid + 8 + 0.5, kMid + 0.5);
    const Imath::V3d p = cam.origin() + d * (-cam.origin().y / d.y);
    const Imath::V3d l = Imath::V3d(100, 50, 0) - p;
    // The filter averages a nearly linear function over a symmetric footprint.
    EXPECT_NEAR(pixel(f, kMid + 8, kMid).x, l.y / l.length(), 5e-4);
}

TEST(Shading, SpecularHighlightAtTheMirrorDirection) {
    SceneBuilder b;
    b.add("plane", square(50), material({0, 0, 0}, {0.2, 0.2, 0.2}, {0.5, 0.5, 0.5}, 10));
    b.light("lamp", {0, 200, 0}, {1, 1, 1}, {0, 0, 0});
    const Film f = render(b, top_camera(1));
    // Light, eye and normal all along +y: R.V = 1, so kd + ks.
    EXPECT_TRUE(near(pixel(f, kMid, kMid), {0.7, 0.7, 0.7}, 1e-5));
}

// A light 1 km away in the xy plane, at angle theta from the plane's normal
// with cos theta = `cos_theta`, seen from straight above: at the middle pixel
// N.L = cos theta, and R (L mirrored about N) makes the same angle with
// V = +y, so R.V = cos theta too. So far off, L hardly turns across the
// pixel's footprint, and the 1 degree view keeps V's turn to a few 1e-4.
Imath::V3d far_light(double cos_theta) {
    const double sin_theta = std::sqrt(1 - cos_theta * cos_theta);
    return Imath::V3d(1e5 * sin_theta, 1e5 * cos_theta, 0);
}

TEST(Shading, SpecularIsRDotVToTheGlossinessAwayFromTheMirror) {
    // ks = 1, kd = ka = 0: the middle pixel is (R.V)^glossiness, worked out
    // by hand: 0.9^10 = 0.3486784401, 0.5^10 = 1/1024, 0.9^80 = 2.18474501e-4,
    // 0.5^80 = 8.3e-25 (black).
    struct Case {
        double r_dot_v, glossiness, want;
    };
    for (const Case& c : {Case{0.9, 1, 0.9}, Case{0.5, 1, 0.5}, Case{0.9, 10, 0.3486784401}, Case{0.5, 10, 0.0009765625},
                          Case{0.9, 80, 2.18474501e-4}, Case{0.5, 80, 0}}) {
        SceneBuilder b;
        b.add("plane", square(50), material({0, 0, 0}, {0, 0, 0}, {1, 1, 1}, c.glossiness));
        b.light("lamp", far_light(c.r_dot_v), {1, 1, 1}, {0, 0, 0});
        const Film f = render(b, top_camera(1));
        // 0.2% of the value: 0.9^80 and 0.9^79 differ by 11%, 0.9^10 and
        // 0.9^11 by 10%.
        EXPECT_NEAR(pixel(f, kMid, kMid).x, c.want, 2e-3 * c.want + 1e-9)
            << "R.V " << c.r_dot_v << ", glossiness " << c.glossiness;
    }
}

TEST(Shading, AHugeGlossinessKeepsTheMirrorHighlightFinite) {
    // At the mirror direction R.V is 1, so the highlight is the specular
    // colour whatever the glossiness; computed, R.V can round a few ulps
    // above 1, and 1.0000000000000002^1e300 is infinite. Across 1000 light
    // directions each mirrored into the eye, the highlight stays exactly 1.
    Material m = material({0, 0, 0}, {0, 0, 0}, {1, 1, 1}, 1e300);
    const Imath::V3d n(0, 1, 0);
    for (int i = 1; i < 1000; ++i) {
        const double a = i * M_PI / 2000;  // 0 to 90 degrees from the normal
        const Imath::V3d to_light(std::sin(a), std::cos(a), 0), to_eye(-std::sin(a), std::cos(a), 0);
        const Imath::V3d c = phong_direct(m, n, to_light, to_eye, {1, 1, 1});
        ASSERT_TRUE(std::isfinite(c.x)) << "at " << a;
        EXPECT_LE(c.x, 1.0) << "at " << a;
    }
}

TEST(Shading, DiffuseAndSpecularAddAtOneLight) {
    // kd 0.25 at N.L = 0.5 plus ks 1 at R.V = 0.5 with glossiness 10:
    // 0.125 + 1/1024.
    SceneBuilder b;
    b.add("plane", square(50), material({0, 0, 0}, {0.25, 0.25, 0.25}, {1, 1, 1}, 10));
    b.light("lamp", far_light(0.5), {1, 1, 1}, {0, 0, 0});
    const Film f = render(b, top_camera(1));
    EXPECT_NEAR(pixel(f, kMid, kMid).x, 0.125 + 0.0009765625, 1e-4);
}

TEST(Shading, SpecularAndLightColoursMultiplyPerChannel) {
    // At the mirror direction (R.V = N.L = 1): light (0.5, 1, 0.8) times
    // ks (1, 0.5, 0.25) is (0.5, 0.5, 0.2); kd 0 and no ambient.
    SceneBuilder b;
    b.add("plane", square(50), material({0, 0, 0}, {0, 0, 0}, {1, 0.5, 0.25}, 10));
    b.light("lamp", {0, 200, 0}, {0.5, 1, 0.8}, {0, 0, 0});
    const Film f = render(b, top_camera(1));
    EXPECT_TRUE(near(pixel(f, kMid, kMid), {0.5, 0.5, 0.2}, 1e-5));
}

TEST(Shading, NoSpecularFromALightBelowTheFace) {
    // The eye 45 degrees off the normal, V = (1, 1, 0)/sqrt2, and a light
    // just under the plane on the other side, L = (-0.99, -0.1, 0)/|.|:
    // N.L < 0, yet R = 2(N.L)N - L = (0.99, -0.1, 0)/|.| has R.V = 0.63 > 0,
    // so only the N.L gate keeps this highlight off. kd 0, ks 1: black.
    SceneBuilder b;
    b.add("plane", square(50), material({0, 0, 0}, {0, 0, 0}, {1, 1, 1}, 1));
    b.light("lamp", {-0.99e5, -0.1e5, 0}, {1, 1, 1}, {0, 0, 0});
    RenderCamera cam = top_camera(1);
    cam.camera_to_world = look_at({100, 100, 0}, {0, 0, 0});
    const Film f = render(b, cam);
    EXPECT_FLOAT_EQ(alpha(f, kMid, kMid), 1.0f) << "the plane fills the middle pixel";
    EXPECT_EQ(pixel(f, kMid, kMid), Imath::V3d(0, 0, 0));

    // The shading function on its own, with the same vectors.
    const Imath::V3d n(0, 1, 0), l = Imath::V3d(-0.99, -0.1, 0).normalized(), v = Imath::V3d(1, 1, 0).normalized();
    ASSERT_GT((n * (2 * n.dot(l)) - l).dot(v), 0.6);
    EXPECT_EQ(phong_direct(material({0, 0, 0}, {1, 1, 1}, {1, 1, 1}, 1), n, l, v, {1, 1, 1}), Imath::V3d(0, 0, 0));
    // Mirrored to just above the plane, the light gives its highlight:
    // R = (0.99, 0.1, 0)/|.|, R.V = 1.09 / (0.99504 sqrt2) = 0.7745901497.
    const Imath::V3d above = Imath::V3d(-0.99, 0.1, 0).normalized();
    EXPECT_NEAR(phong_direct(material({0, 0, 0}, {0, 0, 0}, {1, 1, 1}, 1), n, above, v, {1, 1, 1}).x, 0.7745901497, 1e-9);
}

TEST(Shading, InverseSquareFalloffIsRelativeToOneMetre) {
    SceneBuilder b;
    b.add("plane", square(50), material({0, 0, 0}, {1, 1, 1}));
    b.light("lamp", {0, 200, 0}, {1, 1, 1}, {0, 0, 0});
    const Film none = render(b, top_camera());
    const Film inv = render(b, top_camera(), 16, Falloff::InverseSquare);
    EXPECT_NEAR(none.rgba[4 * (kMid * kSize + kMid)], 1.0, 1e-5);
    EXPECT_NEAR(inv.rgba[4 * (kMid * kSize + kMid)], (100.0 / 200) * (100.0 / 200), 1e-5);
}

TEST(Shading, BackFacesGetAmbientOnly) {
    SceneBuilder b;
    b.add("plane", square(50, 0, true), material({0.1, 0.2, 0.3}, {0.6, 0.4, 0.2}));
    b.light("lamp", {0, 200, 0}, {1, 1, 1}, {0.5, 0.5, 0.5});
    const Film f = render(b, top_camera());
    EXPECT_TRUE(near(pixel(f, kMid, kMid), {0.05, 0.1, 0.15}, kFloat));
    EXPECT_FLOAT_EQ(alpha(f, kMid, kMid), 1.0f);
}

TEST(Shading, ALightBehindTheFaceDoesNotLightIt) {
    SceneBuilder b;
    b.add("plane", square(50), material({0.1, 0.1, 0.1}, {1, 1, 1}));
    b.light("lamp", {0, -200, 0}, {1, 1, 1}, {1, 1, 1});
    const Film f = render(b, top_camera());
    EXPECT_TRUE(near(pixel(f, kMid, kMid), {0.1, 0.1, 0.1}, kFloat));
}

TEST(Shading, HardShadowFromAnOccluder) {
    SceneBuilder b;
    b.add("plane", square(50), material({0.2, 0.2, 0.2}, {1, 1, 1}));
    // A 10 cm square halfway between the origin and the light at (200, 200, 0),
    // at the camera's height: out of its view, squarely on the shadow ray.
    b.add("occluder", square(5, 0), material({1, 1, 1}, {1, 1, 1}), Imath::M44d().setTranslation(Imath::V3d(100, 100, 0)));
    b.light("lamp", {200, 200, 0}, {1, 1, 1}, {0.5, 0.5, 0.5});
    const Film f = render(b, top_camera());
    EXPECT_TRUE(near(pixel(f, kMid, kMid), {0.1, 0.1, 0.1}, kFloat)) << "ambient only in the shadow";
    ASSERT_EQ(f.light_names.size(), 1u);
    EXPECT_EQ(f.lights[3 * (kMid * kSize + kMid)], 0.0f);
}

TEST(Shading, ALightsOwnSegmentNeverShadowsIt) {
    SceneBuilder b;
    b.add("plane", square(50), material({0, 0, 0}, {1, 1, 1}));
    // The same occluder, now the light's own bulb (a closed box around it
    // would do the same): it must not shadow its own light.
    b.add("lamp", square(5, 0), material({1, 1, 1}, {1, 1, 1}), Imath::M44d().setTranslation(Imath::V3d(100, 100, 0)));
    b.light("lamp", {100, 100, 0}, {1, 1, 1}, {0, 0, 0});
    const Film f = render(b, top_camera());
    // N.L at the origin towards (100, 100, 0): cos 45deg.
    EXPECT_NEAR(pixel(f, kMid, kMid).x, std::sqrt(0.5), 1e-4);
}

TEST(Shading, ADistantSunShadowsAsWellAsANearLamp) {
    // A 10 cm board 5 cm above the floor, lit from 75 degrees off vertical at
    // distances from 10 m to 100 km: the shadow ray's offset must not grow
    // with the distance, or the board's shadow thins and then vanishes. The
    // sun is towards +x, so the shadow's centre falls 5 cm * tan 75deg to -x;
    // the narrow view there sees floor in full shadow and not the board.
    for (double d : {1e3, 1e5, 1e7}) {
        SceneBuilder b;
        b.add("floor", square(500), material({0.2, 0.2, 0.2}, {1, 1, 1}));
        b.add("board", square(5, 5), material({1, 1, 1}, {1, 1, 1}));
        const double a = 75 * M_PI / 180;
        b.light("sun", {d * std::sin(a), d * std::cos(a), 0}, {1, 1, 1}, {0.5, 0.5, 0.5});
        // The floor point whose ray to the sun passes through the board's centre.
        const double x = -5 * std::tan(a);
        RenderCamera cam;
        cam.camera_to_world = look_at({x, 100, 0}, {x, 0, 0});
        cam.fov = 2 * M_PI / 180;
        cam.width = cam.height = kSize;
        const Film f = render(b, cam);
        EXPECT_TRUE(near(pixel(f, kMid, kMid), {0.1, 0.1, 0.1}, kFloat)) << "sun at " << d << " cm";
    }
}

TEST(Shading, NoAcneNearTheOriginSeenFromFarAway) {
    // A floor around the world origin seen from 30 m and 300 m above through
    // a view about 1.2 m wide, under a light 1 km straight above: every
    // sample is lit (N.L = 1 to 1e-7, kd 1), so every pixel of the light's
    // layer is 1. Where the hit point is taken as the camera's origin plus t
    // times the ray's direction, its error grows with t (6e-5 cm at 6 m in
    // float) past the shadow ray's offset near the origin (1e-5 cm), and
    // samples shadow themselves: speckles.
    for (double height : {3000.0, 30000.0}) {
        SceneBuilder b;
        b.add("floor", square(500), material({0, 0, 0}, {1, 1, 1}));
        b.light("sun", {0, 1e5, 0}, {1, 1, 1}, {0, 0, 0});
        RenderCamera cam = top_camera();
        cam.camera_to_world = look_at({0, height, 0}, {0, 0, 0});
        cam.fov = 2 * std::atan(60 / height);
        const Film f = render(b, cam);
        ASSERT_EQ(f.light_names.size(), 1u);
        int dark = 0;
        for (int p = 0; p < kSize * kSize; ++p)
            if (std::abs(f.lights[3 * p] - 1.0f) > 1e-6f) ++dark;
        EXPECT_EQ(dark, 0) << "pixels not fully lit, seen from " << height << " cm";
    }
}

TEST(Shading, LightsWhoseLayerNamesClashKeepTheirOwn) {
    // Figure a, light b_c and figure a_b, light c are both "a_b_c": the later
    // one is a_b_c_2, and both light the plane.
    SceneBuilder b;
    b.add("plane", square(50), material({1, 1, 1}, {1, 1, 1}));
    b.light("a", {0, 200, 0}, {0, 1, 0}, {0, 0, 0.5}, "b_c");
    b.light("a_b", {0, 300, 0}, {1, 0, 0}, {0, 0, 0}, "c");
    const Film f = render(b, top_camera());
    EXPECT_EQ(f.light_names, (std::vector<std::string>{"a_b_c", "a_b_c_2"}));
    EXPECT_TRUE(near(pixel(f, kMid, kMid), {1, 1, 0.5}, 1e-5));
}

TEST(Shading, NodeColoursAreGouraudAndIgnoreLights) {
    auto p = square(50);
    // Colours linear over the square (constant across the 0-2 diagonal's
    // normal), so the filtered middle pixel is exactly the average of c0, c2.
    p->node_colors = {{1, 0, 0}, {0.5, 0, 0.5}, {0, 0, 1}, {0.5, 0, 0.5}};
    SceneBuilder b;
    b.add("plane", p, material({1, 1, 1}, {1, 1, 1}));
    b.light("lamp", {0, 200, 0}, {0, 5, 0}, {0, 3, 0});  // a strong green light changes nothing
    const Film f = render(b, top_camera(1));
    EXPECT_TRUE(near(pixel(f, kMid, kMid), {0.5, 0, 0.5}, 1e-5));
    // They are in the unlit layer alone, so that relighting can scale the
    // ambient layer without touching them.
    const size_t mid = static_cast<size_t>(kMid) * kSize + kMid;
    for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(f.unlit[3 * mid + c], f.rgba[4 * mid + c]) << c;
        EXPECT_EQ(f.ambient[3 * mid + c], 0.0f) << c;
        EXPECT_EQ(f.lights[3 * mid + c], 0.0f) << c;
    }
}

TEST(Shading, SmoothFacesInterpolateNodeNormals) {
    // A roof: two faces meeting at the ridge x = 0, y = 10, sloping 45 degrees
    // down to x = +-10. Halfway down the right slope (x = 5, y = 5) a flat
    // face has N = (1, 1, 0)/sqrt2, so N.L = cos 45deg under a light straight
    // above; a smooth one interpolates the ridge normal (0, 1, 0) and the eave
    // normal (1, 1, 0)/sqrt2 halfway: N = normalize((0.3536, 0.8536, 0)), N.L = 0.92388.
    const std::vector<Imath::V3d> nodes{{-10, 0, 20}, {0, 10, 20}, {0, 10, -20}, {-10, 0, -20},
                                        {10, 0, 20},  {10, 0, -20}};
    const std::vector<std::vector<uint32_t>> faces{{0, 1, 2, 3}, {1, 4, 5, 2}};
    for (bool smooth : {false, true}) {
        SceneBuilder b;
        b.add("roof", polygon_psurf(nodes, faces, smooth), material({0, 0, 0}, {1, 1, 1}));
        b.light("lamp", {5, 100000, 0}, {1, 1, 1}, {0, 0, 0});
        RenderCamera cam;
        cam.camera_to_world = look_at({5, 100, 0}, {5, 5, 0});
        cam.fov = 2 * M_PI / 180;
        cam.width = cam.height = kSize;
        const Film f = render(b, cam);
        EXPECT_NEAR(pixel(f, kMid, kMid).x, smooth ? 0.92388 : std::sqrt(0.5), smooth ? 1e-3 : 1e-5) << smooth;
    }
}

TEST(Shading, MissingAttributeUsesTheDefaultMaterial) {
    SceneBuilder b;
    b.add("plane", square(50), material({0, 0, 0}, {0, 0, 0}));
    b.scene.figures[0].segments[0].materials.clear();  // face attribute 0 has no attribute
    b.light("lamp", {0, 200, 0}, {1, 1, 1}, {1, 1, 1});
    const Film f = render(b, top_camera());
    // The default material (docs/rendering.md): white, diffuse 0.8, ambient 0.2.
    EXPECT_TRUE(near(pixel(f, kMid, kMid), {1.0, 1.0, 1.0}, 1e-5));
}

TEST(Film, BeautyIsAmbientPlusUnlitPlusTheLightLayers) {
    SceneBuilder b;
    b.add("plane", square(50), material({0.2, 0.1, 0.05}, {0.7, 0.6, 0.5}, {0.3, 0.3, 0.3}, 15));
    b.add("occluder", square(3, 0), material({0.3, 0.3, 0.3}, {0.5, 0.9, 0.5}), Imath::M44d().setTranslation(Imath::V3d(0, 40, 0)));
    b.light("red", {60, 150, 20}, {1, 0.2, 0.1}, {0.1, 0, 0});
    b.light("blue", {-60, 120, -30}, {0.1, 0.2, 1}, {0, 0, 0.2});
    RenderCamera cam = top_camera();
    cam.fov = 40 * M_PI / 180;
    const Film f = render(b, cam);
    ASSERT_EQ(f.light_names, (std::vector<std::string>{"red_seg", "blue_seg"}));
    size_t lit = 0;
    for (size_t p = 0; p < f.pixels(); ++p)
        for (int c = 0; c < 3; ++c) {
            const double sum = double(f.ambient[3 * p + c]) + f.unlit[3 * p + c] + f.lights[3 * (2 * p) + c] +
                               f.lights[3 * (2 * p + 1) + c];
            ASSERT_NEAR(f.rgba[4 * p + c], sum, 4 * kFloat * std::max(1.0, sum)) << "pixel " << p << " channel " << c;
            lit += f.lights[3 * (2 * p) + c] > 0 && f.lights[3 * (2 * p + 1) + c] > 0;
        }
    EXPECT_GT(lit, f.pixels()) << "both lights contribute to most pixels";
}

TEST(Film, AlphaIsCoverage) {
    SceneBuilder b;
    b.add("plane", square(3), material({1, 1, 1}, {0, 0, 0}));  // 6 cm wide in an 17.5 cm view
    b.light("lamp", {0, 200, 0}, {1, 1, 1}, {1, 1, 1});
    const Film f = render(b, top_camera());
    EXPECT_FLOAT_EQ(alpha(f, kMid, kMid), 1.0f);
    EXPECT_FLOAT_EQ(alpha(f, 0, 0), 0.0f);
    EXPECT_EQ(pixel(f, 0, 0), Imath::V3d(0, 0, 0));
    EXPECT_EQ(f.z[0], std::numeric_limits<float>::infinity());
    EXPECT_EQ(f.segment_id[0], 0.0f);
    EXPECT_EQ(f.segment_id[kMid * kSize + kMid], 1.0f);
    EXPECT_EQ(f.figure_id[kMid * kSize + kMid], 1.0f);
    EXPECT_NEAR(f.z[kMid * kSize + kMid], 100.0f, 1e-3);  // camera-space depth
    // Some pixel along the square's edge is partly covered, and premultiplied.
    bool partial = false;
    for (int x = 0; x < kSize; ++x) {
        const float a = alpha(f, x, kMid);
        if (a > 0 && a < 1) {
            partial = true;
            EXPECT_NEAR(pixel(f, x, kMid).x, a, 1e-6);  // unpremultiplied value is exactly 1
        }
    }
    EXPECT_TRUE(partial);
}

TEST(Film, BitIdenticalWhateverTheThreadCount) {
    SceneBuilder b;
    b.add("plane", square(50), material({0.2, 0.1, 0.05}, {0.7, 0.6, 0.5}, {0.3, 0.3, 0.3}, 15));
    b.add("occluder", square(3, 0), material({0.3, 0.3, 0.3}, {0.5, 0.9, 0.5}), Imath::M44d().setTranslation(Imath::V3d(0, 40, 0)));
    b.light("red", {60, 150, 20}, {1, 0.2, 0.1}, {0.1, 0, 0});
    RenderCamera cam = top_camera();
    cam.fov = 40 * M_PI / 180;
    cam.width = 97;  // not a multiple of the tile or packet size
    cam.height = 45;
    Film one(0, 0, {}, {}), two(0, 0, {}, {});
    tbb::task_arena(1).execute([&] { one = render(b, cam, 5); });
    tbb::task_arena(2).execute([&] { two = render(b, cam, 5); });
    EXPECT_EQ(one.rgba, two.rgba);
    EXPECT_EQ(one.z, two.z);
    EXPECT_EQ(one.normal, two.normal);
    EXPECT_EQ(one.lights, two.lights);
    EXPECT_EQ(one.segment_id, two.segment_id);
}

// docs/rendering.md: geometry anywhere within +-1e15 cm is ray-traced, and Z
// is +inf only where nothing was hit. Embree gets a hit's distance as a
// float quotient whose numerator is a product of three coordinates: for a
// square 1e14 cm across seen from 3e14 cm it is about 3e42, beyond float, and
// the hit comes back at distance +inf. (Found by the render fuzz target's
// depth check, fuzz/regressions/render/hit_far_out_at_infinite_depth.)
TEST(Film, AHitFarOutHasAFiniteDepth) {
    SceneBuilder b;
    const Imath::V3d centre(9e14, 0, 9e14);
    b.add("far", square(5e13), material({0.2, 0.2, 0.2}, {0.8, 0.8, 0.8}), Imath::M44d().setTranslation(centre));
    b.light("lamp", centre + Imath::V3d(0, 4e14, 0), {1, 1, 1}, {0, 0, 0});
    RenderCamera cam = top_camera(40);
    cam.camera_to_world = look_at(centre + Imath::V3d(0, 3e14, 0), centre);
    EmbreeScene scene(b.scene, b.pose());
    ASSERT_NO_THROW(check_render_extent(scene, scene.lights(), cam));
    RenderSettings settings;
    settings.spp = 1;
    const Film f = render_image(scene, scene.lights(), cam, settings);
    // The square fills the view's middle, in a plane 3e14 cm down the view axis.
    ASSERT_EQ(f.segment_id[static_cast<size_t>(kMid) * kSize + kMid], 1.0f);
    for (size_t p = 0; p < f.pixels(); ++p) {
        if (f.segment_id[p] == 0) continue;
        ASSERT_NEAR(f.z[p], 3e14, 3e14 * 1e-6) << "pixel " << p;
    }
}

// Shadow-ray origins (docs/rendering.md "Shadow rays"). A floor through the
// world origin, 20 m across as a Jack floor is, under a lamp 2.5 m straight
// above the origin, seen obliquely from 1.5 to 12 m away through a view about
// 16 cm tall: every pixel whose floor point lies within 10 cm of the origin is
// lit, and equals kd * colour * N.L + ka * ambient at that point, with
// N.L = 250 / |lamp - point|. A sample whose shadow ray starts too close to
// the floor meets the floor itself again and loses the lamp: 1 sample of the
// 16 takes 0.7 / 16 = 0.04 off the red channel, 40 times the tolerance.
namespace {

struct FloorCase {
    std::string name;
    std::shared_ptr<Psurf> psurf;
    Imath::M44d global;  // the floor segment's transform
    Imath::V3d normal;   // the floor's unit world normal
};

// A basis (a, n, b) of a floor with unit normal n: a and b span the floor.
void floor_basis(const Imath::V3d& n, Imath::V3d& a, Imath::V3d& b) {
    a = (std::abs(n.x) < 0.9 ? Imath::V3d(1, 0, 0) : Imath::V3d(0, 0, 1)).cross(n).normalized();
    b = a.cross(n);
}

// An n x n grid of square faces 2 * half wide in all, centred on the origin
// of the plane with unit normal `normal`, facing it, its nodes mapped by
// `to_local` (the inverse of the segment's transform).
std::shared_ptr<Psurf> floor_grid(double half, int n, const Imath::V3d& normal, const Imath::M44d& to_local = Imath::M44d()) {
    Imath::V3d a, b;
    floor_basis(normal, a, b);
    std::vector<Imath::V3d> nodes;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            const double s = -half + 2 * half * i / n, t = -half + 2 * half * j / n;
            nodes.push_back((a * s + b * t) * to_local);
        }
    std::vector<std::vector<uint32_t>> faces;
    auto id = [&](int i, int j) { return static_cast<uint32_t>(j * (n + 1) + i); };
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
    // Counter-clockwise seen from the normal's side: (a x b) . n > 0.
    if (a.cross(b).dot(normal) < 0)
        for (auto& f : faces) std::reverse(f.begin(), f.end());
    return polygon_psurf(nodes, faces);
}

Imath::M44d rotation(double x_deg, double y_deg, double z_deg) {
    Imath::M44d m;
    m.setEulerAngles(Imath::V3d(x_deg, y_deg, z_deg) * (M_PI / 180));
    return m;
}

std::vector<FloorCase> floors_through_the_origin() {
    std::vector<FloorCase> cases;
    const Imath::V3d up(0, 1, 0);
    // Jack's floor: level, in the segment's own y = 0 plane.
    cases.push_back({"a level floor", floor_grid(1000, 1, up), Imath::M44d(), up});
    // The same floor as a segment turned every way: level in the world, but
    // tilted in its own frame, whose origin is the world's.
    const Imath::M44d turned = rotation(37, -61, 23);
    cases.push_back({"a level floor turned in its own frame", floor_grid(1000, 1, up, turned.inverse()), turned, up});
    // ... and moved, so that the world origin is 30 cm from the segment's.
    const Imath::M44d moved = turned * Imath::M44d().setTranslation(Imath::V3d(-20, 0, 22));
    cases.push_back({"a level floor turned and moved", floor_grid(1000, 1, up, moved.inverse()), moved, up});
    // A sloping floor, in the world frame.
    const Imath::V3d slope = (up * rotation(17, 0, -11)).normalized();
    cases.push_back({"a sloping floor", floor_grid(1000, 1, slope), Imath::M44d(), slope});
    // Four faces of 10 m meeting at the origin.
    cases.push_back({"a sloping floor of four faces", floor_grid(1000, 2, slope), Imath::M44d(), slope});
    return cases;
}

}  // namespace

TEST(ShadowOrigin, AFloorThroughTheOriginKeepsItsLightNearTheOrigin) {
    const Imath::V3d kd(0.7, 0.6, 0.5), ka(0.2, 0.2, 0.2), color(1, 0.9, 0.8), ambient(0.3, 0.3, 0.3);
    const double lamp_height = 250;
    for (const FloorCase& floor : floors_through_the_origin()) {
        for (double distance : {150.0, 300.0, 600.0, 1200.0}) {
            SceneBuilder b;
            b.add("floor", floor.psurf, material(ka, kd), floor.global);
            const Imath::V3d lamp = floor.normal * lamp_height;
            b.light("lamp", lamp, color, ambient);
            // 30 degrees above the floor, from a direction 35 degrees round.
            Imath::V3d a, c;
            floor_basis(floor.normal, a, c);
            const double el = 30 * M_PI / 180, az = 35 * M_PI / 180;
            const Imath::V3d eye =
                (a * (std::cos(el) * std::sin(az)) + c * (std::cos(el) * std::cos(az)) + floor.normal * std::sin(el)) * distance;
            RenderCamera cam;
            cam.camera_to_world = look_at(eye, {0, 0, 0});
            cam.fov = 2 * std::atan(8 / distance);
            cam.width = cam.height = 64;
            const Film f = render(b, cam);
            int checked = 0, wrong = 0;
            std::string first;
            for (int y = 0; y < cam.height; ++y)
                for (int x = 0; x < cam.width; ++x) {
                    const Imath::V3d d = cam.direction(x + 0.5, y + 0.5);
                    const Imath::V3d o = cam.origin();
                    const Imath::V3d p = o + d * (-o.dot(floor.normal) / d.dot(floor.normal));
                    if (p.length() > 10) continue;
                    ++checked;
                    const Imath::V3d l = lamp - p;
                    const double n_dot_l = l.dot(floor.normal) / l.length();
                    const Imath::V3d want = mul(kd, color) * n_dot_l + mul(ka, ambient);
                    const Imath::V3d got = pixel(f, x, y);
                    if (std::abs(got.x - want.x) > 1e-3 || std::abs(got.y - want.y) > 1e-3 ||
                        std::abs(got.z - want.z) > 1e-3 || alpha(f, x, y) != 1.0f) {
                        if (wrong++ == 0)
                            first = fmt::format("pixel ({}, {}) at {:.2f} cm from the origin: ({:.5f}, {:.5f}, {:.5f}), want "
                                                "({:.5f}, {:.5f}, {:.5f})",
                                                x, y, p.length(), got.x, got.y, got.z, want.x, want.y, want.z);
                    }
                }
            EXPECT_GT(checked, 1000) << floor.name << " from " << distance << " cm";
            EXPECT_EQ(wrong, 0) << floor.name << " from " << distance << " cm: " << wrong << " of " << checked
                                << " pixels near the origin wrong; first " << first;
        }
    }
}

TEST(ShadowOrigin, ABoardHalfAMillimetreAboveAFloorFiveMetresOutShadowsIt) {
    // The shadow ray's offset must stay thinner than any wall worth
    // modelling. A board 0.5 mm (0.05 cm) above a floor, 5 m from the world
    // origin, under a lamp straight above, seen from a camera in the gap
    // between them looking down: every pixel is floor in the board's shadow,
    // ambient only, ka * ambient = 0.06, and its light layer is 0. The floor
    // is a patch 1 m across there, or the 20 m floor through the origin (its
    // offset is the larger), or either turned in its own frame. A board of
    // zero thickness 0.5 mm above the floor is the harder case of a wall
    // 0.5 mm thick: a ray starting inside a closed wall still meets its far
    // side.
    const Imath::V3d centre(500, 0, 0), up(0, 1, 0);
    const Imath::M44d turned = rotation(37, -61, 23);
    struct Case {
        std::string name;
        std::shared_ptr<Psurf> psurf;
        Imath::M44d global;
    };
    const Imath::M44d patch = Imath::M44d().setTranslation(centre);
    const std::vector<Case> cases{
        {"a 1 m patch", floor_grid(50, 1, up), patch},
        {"a 1 m patch turned in its own frame", floor_grid(50, 1, up, patch * (turned * patch).inverse()), turned * patch},
        {"the 20 m floor", floor_grid(1000, 1, up), Imath::M44d()},
        {"the 20 m floor turned in its own frame", floor_grid(1000, 1, up, turned.inverse()), turned},
    };
    for (const Case& c : cases) {
        SceneBuilder b;
        b.add("floor", c.psurf, material({0.2, 0.2, 0.2}, {1, 1, 1}), c.global);
        b.add("board", square(10, 0.05), material({1, 1, 1}, {1, 1, 1}), patch);
        b.light("lamp", centre + Imath::V3d(0, 250, 0), {1, 1, 1}, {0.3, 0.3, 0.3});
        RenderCamera cam = top_camera(40);
        cam.camera_to_world = look_at(centre + Imath::V3d(0, 0.025, 0), centre + Imath::V3d(0.02, 0, 0.01));
        const Film f = render(b, cam);
        ASSERT_EQ(f.light_names.size(), 1u);
        int lit = 0;
        for (int p = 0; p < kSize * kSize; ++p) {
            ASSERT_EQ(f.segment_id[p], 1.0f) << c.name << ": pixel " << p << " does not see the floor";
            if (f.lights[3 * p] != 0.0f || std::abs(f.rgba[4 * p] - 0.06f) > 1e-6f) ++lit;
        }
        EXPECT_EQ(lit, 0) << c.name << ": pixels lit through the board";
    }
}
