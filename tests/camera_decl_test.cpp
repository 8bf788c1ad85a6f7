// The camera declaration (a project extension, docs/language.md): fields,
// defaults, arrow form, errors, and the command line's --camera-xform text.
#include <gtest/gtest.h>

#include "core/expression_text.h"
#include "core/inspect.h"
#include "core/posing.h"
#include "support/test_support.h"

using namespace peabody;
using peabody::test::inspect_json_of;
using peabody::test::load_text;
using peabody::test::matrix_near;

namespace {
constexpr double kDeg = kPi / 180.0;
}

TEST(CameraDecl, BlockSetsEveryField) {
    auto l = load_text(R"(
camera side {
    location = trans(100cm, 50cm, 0cm);
    fov = 30deg;
    vrpd = 2m;
    window = "main";
}
)");
    ASSERT_EQ(l->sink.error_count(), 0u) << l->diagnostics();
    ASSERT_EQ(l->scene.cameras.size(), 1u);
    const Camera& c = l->scene.cameras[0];
    EXPECT_EQ(c.name, "side");
    EXPECT_TRUE(matrix_near(c.location, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 100, 50, 0, 1}));
    EXPECT_NEAR(c.fov, 30 * kDeg, 1e-12);
    EXPECT_NEAR(c.vrpd, 200, 1e-12);
    EXPECT_EQ(c.window, "main");
}

TEST(CameraDecl, DefaultsAndArrowForm) {
    auto l = load_text(R"(
camera a;
camera b->fov = 20deg;
camera a->vrpd = 300cm;
)");
    ASSERT_EQ(l->sink.error_count(), 0u) << l->diagnostics();
    ASSERT_EQ(l->scene.cameras.size(), 2u);
    EXPECT_EQ(l->scene.cameras[0].name, "a");  // in the order first declared
    EXPECT_NEAR(l->scene.cameras[0].fov, 40 * kDeg, 1e-12);  // documented default
    EXPECT_NEAR(l->scene.cameras[0].vrpd, 300, 1e-12);
    EXPECT_TRUE(matrix_near(l->scene.cameras[0].location, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}));
    EXPECT_NEAR(l->scene.cameras[1].fov, 20 * kDeg, 1e-12);
}

TEST(CameraDecl, PosedAndInspected) {
    auto l = load_text("camera c { location = trans(0, 0, 5m); fov = 50deg; }\n");
    ASSERT_EQ(l->sink.error_count(), 0u) << l->diagnostics();
    PosedScene posed = posed_scene(l->scene);
    ASSERT_EQ(posed.cameras.size(), 1u);
    nlohmann::ordered_json j = inspect_json_of(l->scene);
    ASSERT_EQ(j["cameras"].size(), 1u);
    EXPECT_EQ(j["cameras"][0]["name"], "c");
    EXPECT_EQ(j["cameras"][0]["fov_deg"], 50.0);
    EXPECT_EQ(j["cameras"][0]["global"][14], 500.0);  // row by row: the bottom row holds the translation
}

TEST(CameraDecl, Errors) {
    struct Case {
        const char* text;
        const char* message;
    };
    const Case cases[] = {
        {"camera c { fov = 180deg; }\n", "main.env:1:18: error: a camera's fov must lie between 0deg and 180deg, not 180deg"},
        {"camera c { fov = 0deg; }\n", "main.env:1:18: error: a camera's fov must lie between 0deg and 180deg, not 0deg"},
        {"camera c { vrpd = -1cm; }\n", "main.env:1:19: error: a camera's vrpd is a distance in front of it and cannot be negative"},
        {"camera c { fov = 3cm; }\n", "main.env:1:18: error:"},
        {"camera c { psurf = \"x.pss\"; }\n", "main.env:1:12: error: 'psurf' is not a field of a camera"},
        {"figure f { camera c; }\n", "main.env:1:12: error: a camera cannot be declared inside a figure"},
        {"camera a.b;\n", "main.env:1:8: error: camera name 'a.b' must be a single name"},
    };
    for (const Case& c : cases) {
        auto l = load_text(c.text);
        ASSERT_FALSE(l->messages().empty()) << c.text;
        EXPECT_EQ(l->messages()[0].rfind(c.message, 0), 0u) << c.text << "\n" << l->diagnostics();
    }
}

TEST(CameraDecl, MisspeltFieldHint) {
    auto l = load_text("camera c { fvo = 20deg; }\n");
    ASSERT_FALSE(l->messages().empty());
    EXPECT_NE(l->messages()[0].find("did you mean 'fov'"), std::string::npos) << l->diagnostics();
}

TEST(CameraXformText, EvaluatesTheExpressionLanguage) {
    SourceManager sources;
    DiagnosticSink sink;
    auto t = evaluate_transform_text("--camera-xform", "xyz(0deg, 90deg, 0deg) * trans(1m, 0, 0)", sources, sink);
    ASSERT_TRUE(t) << format_diagnostics(sink, sources);
    // Ry(90deg) takes x to -z (docs/conventions.md "Transforms"), then the
    // translation moves it 100 cm.
    EXPECT_TRUE(matrix_near(*t, {0, 0, -1, 0, 0, 1, 0, 0, 1, 0, 0, 0, 100, 0, 0, 1}));
}

TEST(CameraXformText, ErrorsPointIntoTheText) {
    struct Case {
        const char* text;
        const char* first_line;
    };
    const Case cases[] = {
        {"trans(1, 2", "--camera-xform:1:11: error:"},
        {"trans(1,2,3) 4", "--camera-xform:1:14: error: unexpected"},
        {"5cm", "--camera-xform:1:1: error:"},
        {"nosuch(1)", "--camera-xform:1:1: error:"},
    };
    for (const Case& c : cases) {
        SourceManager sources;
        DiagnosticSink sink;
        EXPECT_FALSE(evaluate_transform_text("--camera-xform", c.text, sources, sink)) << c.text;
        const std::string out = format_diagnostics(sink, sources);
        EXPECT_EQ(out.rfind(c.first_line, 0), 0u) << c.text << "\n" << out;
        EXPECT_NE(out.find(std::string("\n") + c.text + "\n"), std::string::npos) << "the source line is shown:\n" << out;
    }
}
