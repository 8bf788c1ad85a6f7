// The command line as a user meets it: subcommands, exit statuses, output.
#include <gtest/gtest.h>

#include <filesystem>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/test_support.h"

using peabody::test::read_text;
using peabody::test::run_peabody;
using peabody::test::TempDir;

namespace {

const char* kElbow = R"(figure arm {
    segment upper_arm { site proximal->location = trans(0,0,0); site distal->location = trans(0,0,30); }
    segment lower_arm { site proximal->location = trans(0,0,0); }
    joint elbow { connect upper_arm.distal to lower_arm.proximal; type = R(1,0,0); displacement = (90deg); }
    location = trans(0,100,0);
}
)";

const char* kCube = R"({ a cube }
0 0 0  0 100 0  100 100 0  100 0 0
0 0 100  0 100 100  100 100 100  100 0 100
;;
1 2 3 4; 1 4 8 5; 3 7 8 4; 1 5 6 2; 5 8 7 6; 2 6 7 3;
;;
)";

}  // namespace

TEST(Cli, Version) {
    auto r = run_peabody({"--version"});
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_EQ(r.out.rfind("peabody ", 0), 0u) << r.out;
}

TEST(Cli, UsageErrorsExitTwo) {
    EXPECT_EQ(run_peabody({}).exit_code, 2);
    EXPECT_EQ(run_peabody({"frobnicate"}).exit_code, 2);
    EXPECT_EQ(run_peabody({"check"}).exit_code, 2);
    EXPECT_EQ(run_peabody({"inspect", "x.env", "--no-such-flag"}).exit_code, 2);
}

// --limit NAME=VALUE is checked as it is parsed: a known name, a whole
// number from 1 to the limit's ceiling (docs/limits.md).
TEST(Cli, LimitOverridesAreChecked) {
    TempDir dir;
    dir.write("main.env", "x = 1;\n");
    const std::pair<std::vector<std::string>, std::string> cases[] = {
        {{"--limit", "expresion-depth=4"}, "unknown limit 'expresion-depth'"},
        {{"--limit", "expresion-depth=4"}, "(did you mean 'expression-depth'?)"},
        {{"--limit", "spp"}, "expected NAME=VALUE"},
        {{"--limit", "spp=0"}, "limit spp: expected a whole number from 1 to 16777216, not '0'"},
        {{"--limit", "spp=12x"}, "not '12x'"},
        {{"--limit", "expression-depth=4001"}, "limit expression-depth: 4001 is more than its ceiling 4000"},
    };
    for (const auto& [args, message] : cases) {
        std::vector<std::string> all = {"check", "main.env"};
        all.insert(all.end(), args.begin(), args.end());
        peabody::test::RunResult r = run_peabody(all, dir.path().string());
        EXPECT_EQ(r.exit_code, 2) << args[1];
        EXPECT_NE(r.err.find(message), std::string::npos) << args[1] << ": " << r.err;
    }
    // A raised limit takes effect: 300 levels pass with expression-depth=300.
    std::string deep = "x = ";
    for (int i = 0; i < 299; ++i) deep += "(";
    deep += "1";
    for (int i = 0; i < 299; ++i) deep += ")";
    dir.write("deep.env", deep + ";\n");
    EXPECT_EQ(run_peabody({"check", "deep.env"}, dir.path().string()).exit_code, 2);
    EXPECT_EQ(run_peabody({"check", "deep.env", "--limit", "expression-depth=300"}, dir.path().string()).exit_code, 0);
}

// `peabody limits` lists each limit with the default and ceiling of docs/limits.md.
TEST(Cli, LimitsAreListed) {
    peabody::test::RunResult r = run_peabody({"limits"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const char* row : {"expression-depth              256           4000",
                            "psurf-nodes              16000000     4294967295",
                            "spp                         65536       16777216"})
        EXPECT_NE(r.out.find(row), std::string::npos) << row << "\n" << r.out;
}

TEST(Cli, InspectTextGolden) {
    TempDir dir;
    dir.write("elbow.env", kElbow);
    auto r = run_peabody({"inspect", "elbow.env"}, dir.path().string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // By hand: the upper arm hangs from its proximal site at the location;
    // the lower arm is Rx(90) * trans(0,0,30) * trans(0,100,0).
    const std::string I0 = "1.000000 0.000000 0.000000 0.000000 | 0.000000 1.000000 0.000000 0.000000 | 0.000000 0.000000 1.000000 0.000000 | ";
    const std::string expected =
        "figure arm root=upper_arm.proximal\n"
        "  location " + I0 + "0.000000 100.000000 0.000000 1.000000\n"
        "  segment upper_arm\n"
        "    global " + I0 + "0.000000 100.000000 0.000000 1.000000\n"
        "    site proximal " + I0 + "0.000000 100.000000 0.000000 1.000000\n"
        "    site distal " + I0 + "0.000000 100.000000 30.000000 1.000000\n"
        "  segment lower_arm\n"
        "    global 1.000000 0.000000 0.000000 0.000000 | 0.000000 0.000000 1.000000 0.000000 | 0.000000 -1.000000 0.000000 0.000000 | 0.000000 100.000000 30.000000 1.000000\n"
        "    site proximal 1.000000 0.000000 0.000000 0.000000 | 0.000000 0.000000 1.000000 0.000000 | 0.000000 -1.000000 0.000000 0.000000 | 0.000000 100.000000 30.000000 1.000000\n"
        "  joint elbow upper_arm.distal -> lower_arm.proximal R(1,0,0) (90.000000)\n";
    EXPECT_EQ(r.out, expected);
}

TEST(Cli, InspectJsonSchema) {
    TempDir dir;
    dir.write("elbow.env", std::string(kElbow) + "figure lamp { light bulb { site base->location = trans(0,0,0); color = (1, 0.9, 0.8); } location = trans(1,2,3); }\n");
    auto r = run_peabody({"inspect", "elbow.env", "--json"}, dir.path().string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    nlohmann::json j = nlohmann::json::parse(r.out);
    const auto& arm = j.at("figures")[0];
    EXPECT_EQ(arm.at("name"), "arm");
    EXPECT_EQ(arm.at("root"), "upper_arm.proximal");
    EXPECT_EQ(arm.at("location").size(), 16u);
    EXPECT_EQ(arm.at("location")[13], 100.0);  // translation at indices 12-14
    const auto& seg = arm.at("segments")[1];
    for (const char* key : {"name", "psurf", "global", "sites"}) EXPECT_TRUE(seg.contains(key)) << key;
    EXPECT_EQ(seg.at("sites")[0].at("global").size(), 16u);
    const auto& joint = arm.at("joints")[0];
    for (const char* key : {"name", "from", "to", "type", "displacement", "ulimit", "llimit"}) EXPECT_TRUE(joint.contains(key)) << key;
    EXPECT_EQ(joint.at("displacement"), nlohmann::json::array({90.0}));
    ASSERT_EQ(j.at("lights").size(), 1u);
    EXPECT_EQ(j.at("lights")[0].at("position"), nlohmann::json::array({1.0, 2.0, 3.0}));
    EXPECT_TRUE(j.at("psurfs").is_array());
}

// A string in a file may hold bytes that are not UTF-8; JSON output replaces
// them with U+FFFD instead of failing (found by fuzzing).
TEST(Cli, InspectJsonReplacesInvalidUtf8) {
    TempDir dir;
    dir.write("main.env", "camera c { window = \"w\xff\"; }\n");
    peabody::test::RunResult r = run_peabody({"inspect", "main.env", "--json"}, dir.path().string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["cameras"][0]["window"], "w\xef\xbf\xbd");
}

TEST(Cli, InspectPrintsNothingOnError) {
    TempDir dir;
    dir.write("bad.env", "figure f { location = 5; }\n");
    auto r = run_peabody({"inspect", "bad.env", "--json"}, dir.path().string());
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_NE(r.err.find("bad.env:1:23: error:"), std::string::npos) << r.err;
}

TEST(Cli, CheckWarningsExitZero) {
    TempDir dir;
    dir.write("w.env", "x = y + 1;\n");
    auto r = run_peabody({"check", "w.env"}, dir.path().string());
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_NE(r.err.find("w.env:1:5: warning: variable 'y' is used before it is assigned a value; taken as 0"), std::string::npos) << r.err;
    EXPECT_NE(r.out.find("0 errors, 1 warning"), std::string::npos) << r.out;
}

// A figure file checked on its own (A.3.9.2, the braces the scan misplaced
// put right): a figure named after the file, its body checked with its
// parameters unbound. trans(width,height,0) and what is computed from a
// parameter (half) are not checked, nor warned about; the unknown attribute
// is an error all the same.
TEST(Cli, CheckAFigureFileOnItsOwn) {
    TempDir dir;
    dir.write("x.pss", kCube);
    dir.write("y.pss", kCube);
    const std::string thing = R"(figure (height,width) {
    segment x {
        psurf = "x.pss";
        site base->location = trans(0,0,0);
        site p->location = trans(width,height,0);
    }
    half = width / 2;
    site x.q->location = trans(half, 0, 0);
    segment y {
        psurf = "y.pss";
        site base->location = trans(0,0,0);
    }
    joint elbow {
        connect x.p to y.base;
        type = R(0,0,1);
        displacement = (height / 1cm * 1deg);
    }
}
)";
    dir.write("thing.fig", thing);
    auto r = run_peabody({"check", "thing.fig"}, dir.path().string());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    EXPECT_EQ(r.out, "thing.fig: 1 figure, 2 segments, 1 joint, 2 psurfs, 0 motions; 0 errors, 0 warnings\n");

    std::string bad = thing;
    bad.replace(bad.find("        psurf = \"y.pss\";"), 0, "        attribute = nothere;\n");
    dir.write("bad.fig", bad);
    r = run_peabody({"check", "bad.fig"}, dir.path().string());
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err, "bad.fig:10:21: error: unknown attribute 'nothere' (segment 'y' of figure 'bad')\n"
                     "        attribute = nothere;\n"
                     "                    ^\n"
                     "bad.fig: 1 figure, 2 segments, 1 joint, 2 psurfs, 0 motions; 1 error, 0 warnings\n");
}

// A posture file on its own (A.3.10): its names are the reading figure's,
// so nothing is built; what its values say is checked.
TEST(Cli, CheckAPostureFileOnItsOwn) {
    TempDir dir;
    dir.write("standing.post", R"(posture (length) {
    root = lower_torso.distal;
    joint left_shoulder->displacement = (10deg, 0deg, 5deg);
    location = trans(length, 0cm, 0cm);
}
)");
    auto r = run_peabody({"check", "standing.post"}, dir.path().string());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    EXPECT_EQ(r.out, "standing.post: 0 figures, 0 segments, 0 joints, 0 psurfs, 0 motions; 0 errors, 0 warnings\n");

    dir.write("bad.post", "posture {\n    location = 5cm;\n}\n");
    r = run_peabody({"check", "bad.post"}, dir.path().string());
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("bad.post:2:16: error: expected a transform"), std::string::npos) << r.err;
}

// A motion group file on its own (A.3.11, with the typeset quotes): its
// motions, with fig, start and durate unbound; a figure named in it but not
// held by it is the reading environment's. A bad velocity control is still
// an error.
TEST(Cli, CheckAMotionGroupFileOnItsOwn) {
    TempDir dir;
    const std::string move = R"(motiongroup (fig, start, durate) {
    motion arm4 {
        figure = fig;
        type = "joint";
        starttime = start + (0 * durate);
        duration = 0.67 * durate;
        velocitycontrol = "constant";
        data = (3,jointref(fig,''joint4''),(0.00deg,0.00deg)
        ,jointref(fig,''joint3''),(0.00deg,0.00deg)
        ,jointref(fig,''joint2''),(0.00deg,0.00deg)
        );
    }
    motion chain {
        figure = (figure)human;
        type = "figure";
        starttime = 1sec;
        duration = 2sec;
        velocitycontrol = "constant";
        data = (trans(5.62cm, 0.00cm, -202.27cm));
    }
}
)";
    dir.write("move.mgp", move);
    auto r = run_peabody({"check", "move.mgp"}, dir.path().string());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    EXPECT_EQ(r.out, "move.mgp: 0 figures, 0 segments, 0 joints, 0 psurfs, 2 motions; 0 errors, 0 warnings\n");

    std::string bad = move;
    bad.replace(bad.rfind("\"constant\""), 10, "\"sudden\"");
    dir.write("bad.mgp", bad);
    r = run_peabody({"check", "bad.mgp"}, dir.path().string());
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("bad.mgp:18:27: error: unknown velocity control \"sudden\""), std::string::npos) << r.err;
}

// Only check reads such a file on its own: an environment it is not.
TEST(Cli, InspectRefusesAFigureFile) {
    TempDir dir;
    dir.write("thing.fig", "figure { segment x { site base->location = trans(0,0,0); } }\n");
    auto r = run_peabody({"inspect", "thing.fig"}, dir.path().string());
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("thing.fig:1:1: error: a figure without a name belongs in a figure file"), std::string::npos)
        << r.err;
}

TEST(Cli, WarningsAsErrors) {
    TempDir dir;
    dir.write("w.env", "x = y + 1;\n");
    EXPECT_EQ(run_peabody({"check", "--werror", "w.env"}, dir.path().string()).exit_code, 2);
    dir.write("clean.env", "x = 1;\n");
    EXPECT_EQ(run_peabody({"check", "--werror", "clean.env"}, dir.path().string()).exit_code, 0);
}

TEST(Cli, SearchFoldersFromFlagsAndEnvironment) {
    TempDir dir;
    dir.write("scene/main.env", "include \"parts.env\";\nfigure f { segment s { psurf = \"cube.pss\"; } }\n");
    dir.write("lib/parts.env", "x = 1;\n");
    dir.write("shapes/cube.pss", kCube);
    auto missing = run_peabody({"check", "scene/main.env"}, dir.path().string());
    EXPECT_EQ(missing.exit_code, 2);
    auto with_flags = run_peabody({"check", "scene/main.env", "-I", "lib", "-I", "shapes"}, dir.path().string());
    EXPECT_EQ(with_flags.exit_code, 0) << with_flags.err;
    auto with_env = run_peabody({"check", "scene/main.env"}, dir.path().string(), {"PEABODY_PATH=" + (dir.path() / "lib").string() + ":" + (dir.path() / "shapes").string()});
    EXPECT_EQ(with_env.exit_code, 0) << with_env.err;
}

TEST(Cli, BpsConvertsAndIsPreferred) {
    TempDir dir;
    dir.write("cube.pss", kCube);
    dir.write("scene.env", "figure f { segment s { psurf = \"cube.pss\"; site base->location = trans(0,0,0); } }\n");
    auto r = run_peabody({"bps", "cube.pss"}, dir.path().string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ASSERT_TRUE(std::filesystem::exists(dir.path() / "cube.bps"));
    // With the text gone, the environment still loads from the binary form.
    std::filesystem::remove(dir.path() / "cube.pss");
    auto j = run_peabody({"inspect", "scene.env", "--json"}, dir.path().string());
    ASSERT_EQ(j.exit_code, 0) << j.err;
    auto parsed = nlohmann::json::parse(j.out);
    EXPECT_EQ(parsed.at("psurfs")[0].at("nodes"), 8);
    EXPECT_EQ(parsed.at("psurfs")[0].at("faces"), 6);
    // An explicit output name.
    dir.write("cube.pss", kCube);
    EXPECT_EQ(run_peabody({"bps", "cube.pss", "other.bps"}, dir.path().string()).exit_code, 0);
    EXPECT_TRUE(std::filesystem::exists(dir.path() / "other.bps"));
}

TEST(Cli, BpsOfBrokenPsurfWritesNothing) {
    TempDir dir;
    dir.write("bad.pss", "0 0 0\n1 0 0\n;;\n1 2 3;\n;;\n");
    auto r = run_peabody({"bps", "bad.pss"}, dir.path().string());
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("bad.pss:4:5: error: face index 3 is out of range: the psurf has 2 nodes"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir.path() / "bad.bps"));
    for (const auto& entry : std::filesystem::directory_iterator(dir.path()))
        EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
}

TEST(Cli, IncludeFolderBeforeTheScene) {
    TempDir dir;
    dir.write("scene.env", "include \"parts.env\";\n");
    dir.write("lib/parts.env", "site f.s.base->location = trans(0,0,0);\n");
    auto r = run_peabody({"inspect", "-I", "lib", "scene.env", "--json"}, dir.path().string());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(run_peabody({"check", "-I", "lib", "-I", "other", "scene.env"}, dir.path().string()).exit_code, 0);
}

TEST(Cli, ControlBytesDoNotCutDiagnostics) {
    TempDir dir;
    dir.write("nul.env", std::string("x = 1 +\0 2;\ny = 1deg + 1cm;\n", 28));
    auto r = run_peabody({"check", "nul.env"}, dir.path().string());
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("nul.env:1:8: error: unexpected byte 0x00\nx = 1 +? 2;\n       ^\n"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("nul.env:2:10: error: cannot add an angle and a distance\n"), std::string::npos) << r.err;
}

TEST(Cli, DiagnosticsInReadingOrder) {
    TempDir dir;
    // The resolver's error (line 1) is found after the loader's (line 2), but printed first.
    dir.write("order.env", "figure f { segment s { attribute = nothere; } }\nx = 1 / 0;\n");
    auto r = run_peabody({"check", "order.env"}, dir.path().string());
    size_t first = r.err.find("order.env:1:");
    size_t second = r.err.find("order.env:2:");
    ASSERT_NE(first, std::string::npos) << r.err;
    ASSERT_NE(second, std::string::npos) << r.err;
    EXPECT_LT(first, second);
}

TEST(Cli, JsonWithoutRoundingNoise) {
    TempDir dir;
    dir.write("j.env", "figure f { segment a { site p->location = trans(0,0,0); } segment b { site p->location = trans(0,0,0); }\n"
                       "joint j { connect a.p to b.p; type = R(0,0,1); displacement = (30deg); ulimit = (60deg); } }\n");
    auto r = run_peabody({"inspect", "j.env", "--json"}, dir.path().string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto j = nlohmann::json::parse(r.out);
    const auto& joint = j.at("figures")[0].at("joints")[0];
    EXPECT_EQ(joint.at("displacement")[0].get<double>(), 30.0);  // exactly, not 29.999999999999996
    EXPECT_EQ(joint.at("ulimit")[0].get<double>(), 60.0);
    // cos 30 keeps its digits.
    EXPECT_EQ(j.at("figures")[0].at("segments")[1].at("global")[0].get<double>(), std::cos(30 * M_PI / 180));
}

TEST(Cli, ByteOrderMarkIsIgnored) {
    TempDir dir;
    dir.write("bom.env", "\xEF\xBB\xBFx = 1;\n");
    EXPECT_EQ(run_peabody({"check", "bom.env"}, dir.path().string()).exit_code, 0);
}

// Every number option of every command is checked as it is parsed, with
// peabody's own words: what it expected, from where to where, and what it
// got; nothing is read or written. The ranges are the options' own.
TEST(Cli, NumberOptionsSayWhatTheyExpected) {
    TempDir dir;
    struct Case {
        std::vector<std::string> args;
        std::string err;
    };
    const Case cases[] = {
        {{"render", "x.env", "-o", "x.png", "--spp", "0"},
         "peabody render: error: --spp: expected a whole number from 1 to 16777216, not '0'\n"},
        // Given again, each value is checked; the last one counts.
        {{"render", "x.env", "-o", "x.png", "--spp", "1", "--spp", "2.5"},
         "peabody render: error: --spp: expected a whole number from 1 to 16777216, not '2.5'\n"},
        {{"render", "x.env", "-o", "x.png", "-t", "5000"},
         "peabody render: error: --threads: expected a whole number from 0 to 4096, not '5000'\n"},
        {{"render", "x.env", "-o", "x.png", "--fps", "0"},
         "peabody render: error: --fps: expected a number from 0.001 to 1000000, not '0'\n"},
        {{"render", "x.env", "-o", "x.png", "--fov", "inf"},
         "peabody render: error: --fov: expected a number from 0.001 to 179, not 'inf'\n"},
        {{"render", "x.env", "-o", "x.png", "-f", "0x10"},
         "peabody render: error: --frame: expected a whole number from 0 to 2147483647, not '0x10'\n"},
        {{"golden", "record", "--dir", "g", "--spp", "1", "--spp", "2.5"},
         "peabody golden record: error: --spp: expected a whole number from 1 to 16777216, not '2.5'\n"},
        {{"golden", "record", "--dir", "g", "--failing-fraction", "2"},
         "peabody golden record: error: --failing-fraction: expected a number from 0 to 1, not '2'\n"},
        {{"golden", "check", "--dir", "g", "-t", "-1"},
         "peabody golden check: error: --threads: expected a whole number from 0 to 4096, not '-1'\n"},
        {{"contact-sheet", "f.####.png", "-o", "s.png", "--gap", "2000"},
         "peabody contact-sheet: error: --gap: expected a whole number from 0 to 1024, not '2000'\n"},
        {{"contact-sheet", "f.####.png", "-o", "s.png", "--fps", "1001"},
         "peabody contact-sheet: error: --fps: expected a number from 0.001 to 1000, not '1001'\n"},
        {{"relight", "in.exr", "--study", "s.png", "--tile-width", "0"},
         "peabody relight: error: --tile-width: expected a whole number from 1 to 8192, not '0'\n"},
        {{"inspect", "x.env", "--time", "nan"},
         "peabody inspect: error: --time: expected a number from -1000000000 to 1000000000, not 'nan'\n"},
        {{"posture", "x.env", "--figure", "f", "-f", "12.0"},
         "peabody posture: error: --frame: expected a whole number from 0 to 2147483647, not '12.0'\n"},
        {{"posture", "x.env", "--figure", "f", "-f", "1", "--fps", "abc"},
         "peabody posture: error: --fps: expected a number from 0.001 to 1000000, not 'abc'\n"},
    };
    for (const Case& c : cases) {
        const peabody::test::RunResult r = run_peabody(c.args, dir.path().string());
        EXPECT_EQ(r.exit_code, 2) << c.err;
        EXPECT_EQ(r.err, c.err);
        EXPECT_EQ(r.out, "");
    }
    EXPECT_TRUE(std::filesystem::is_empty(dir.path())) << "nothing is written for bad input";
}

// A number option given again takes the last value, as every option does.
TEST(Cli, RepeatedNumberOptionsTakeTheLast) {
    TempDir dir;
    dir.write("elbow.env", kElbow);
    const auto r = run_peabody({"inspect", "elbow.env", "--json", "-f", "1", "-f", "36", "--fps", "10", "--fps", "12"},
                               dir.path().string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j.at("frame"), 36);
    EXPECT_EQ(j.at("fps"), 12.0);
    EXPECT_EQ(j.at("time"), 3.0);  // 36 / 12
    const auto p = run_peabody({"posture", "elbow.env", "--figure", "arm", "--time", "1", "--time", "2.5"},
                               dir.path().string());
    ASSERT_EQ(p.exit_code, 0) << p.err;
    EXPECT_EQ(p.out.rfind("// Posture of figure arm at 2.5sec in elbow.env", 0), 0u) << p.out;
}

// `bps` says what it wrote, like the other commands, unless -q.
TEST(Cli, BpsSaysWhatItWrote) {
    TempDir dir;
    dir.write("cube.pss", kCube);
    auto r = run_peabody({"bps", "cube.pss"}, dir.path().string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "wrote cube.bps (8 nodes, 6 faces)\n");
    EXPECT_EQ(r.err, "");
    auto q = run_peabody({"bps", "cube.pss", "other.bps", "-q"}, dir.path().string());
    ASSERT_EQ(q.exit_code, 0) << q.err;
    EXPECT_EQ(q.out, "");
    EXPECT_TRUE(std::filesystem::exists(dir.path() / "other.bps"));
}

// Every command that writes a file creates its missing folders, as render
// does; a folder that cannot be made (a file in the way) is an error.
TEST(Cli, WritersCreateMissingFolders) {
    TempDir dir;
    dir.write("cube.pss", kCube);
    dir.write("elbow.env", kElbow);
    dir.write("blocker", "a file where a folder should be");
    const struct {
        std::vector<std::string> args;
        std::string written;
    } cases[] = {
        {{"bps", "cube.pss", "out/bps/cube.bps"}, "out/bps/cube.bps"},
        {{"fmt", "elbow.env", "-o", "out/fmt/elbow.env"}, "out/fmt/elbow.env"},
        {{"posture", "elbow.env", "--figure", "arm", "--time", "0", "-o", "out/posture/arm.post"},
         "out/posture/arm.post"},
    };
    for (const auto& c : cases) {
        const auto r = run_peabody(c.args, dir.path().string());
        EXPECT_EQ(r.exit_code, 0) << c.args[0] << ": " << r.err;
        EXPECT_TRUE(std::filesystem::is_regular_file(dir.path() / c.written)) << c.written;
    }
    EXPECT_EQ(read_text((dir.path() / "out/fmt/elbow.env").string()),
              run_peabody({"fmt", "elbow.env"}, dir.path().string()).out);
    const auto blocked = run_peabody({"posture", "elbow.env", "--figure", "arm", "--time", "0", "-o", "blocker/arm.post"},
                                     dir.path().string());
    EXPECT_EQ(blocked.exit_code, 1);
    EXPECT_EQ(blocked.err,
              "peabody posture: error: cannot write 'blocker/arm.post': cannot create the folder 'blocker': Not a "
              "directory\n");
    const auto bps = run_peabody({"bps", "cube.pss", "blocker/cube.bps"}, dir.path().string());
    EXPECT_EQ(bps.exit_code, 1);
    EXPECT_EQ(bps.err,
              "blocker/cube.bps: error: cannot write 'blocker/cube.bps': cannot create the folder 'blocker': Not a "
              "directory\n");
}

// A command that does not exist is named as such, with the closest command
// when one is close (two edits at most), else where the commands are listed.
TEST(Cli, UnknownCommandsAreNamed) {
    const auto chek = run_peabody({"chek", "scene.env"});
    EXPECT_EQ(chek.exit_code, 2);
    EXPECT_EQ(chek.err, "peabody: error: unknown command 'chek'; did you mean 'check'?\n");
    EXPECT_EQ(chek.out, "");
    const auto nosuch = run_peabody({"nosuch"});
    EXPECT_EQ(nosuch.exit_code, 2);
    EXPECT_EQ(nosuch.err.rfind("peabody: error: unknown command 'nosuch'; the commands are check, inspect, bps, ", 0),
              0u)
        << nosuch.err;
    EXPECT_NE(nosuch.err.find(", completion (peabody --help says what each does)\n"), std::string::npos) << nosuch.err;
    // The same one level down.
    const auto recrd = run_peabody({"golden", "recrd", "--dir", "g"});
    EXPECT_EQ(recrd.exit_code, 2);
    EXPECT_EQ(recrd.err, "peabody golden: error: unknown command 'recrd'; did you mean 'record'?\n");
}

// Without a command: the usage, with the commands, and a short error line.
TEST(Cli, NoCommandPrintsTheUsage) {
    for (const std::vector<std::string>& args : {std::vector<std::string>{}, std::vector<std::string>{"golden"}}) {
        const std::string command = args.empty() ? "peabody" : "peabody golden";
        const auto r = run_peabody(args);
        EXPECT_EQ(r.exit_code, 2) << command;
        EXPECT_EQ(r.out, "") << command;
        EXPECT_NE(r.err.find("Subcommands:\n"), std::string::npos) << r.err;
        EXPECT_NE(r.err.find(args.empty() ? "\n  render " : "\n  record "), std::string::npos) << r.err;
        const std::string last = command + ": error: no command given\n";
        ASSERT_GE(r.err.size(), last.size()) << r.err;
        EXPECT_EQ(r.err.substr(r.err.size() - last.size()), last) << r.err;
    }
}

// Options a command does not have are named as given, with the closest option
// of that command when one is close; they are told before a required option
// missing, which they may be the misspelling of. Arguments left over are
// named in the order given.
TEST(Cli, UnknownOptionsAndArgumentsAreNamed) {
    const std::pair<std::vector<std::string>, std::string> cases[] = {
        {{"render", "x.env", "-o", "x.png", "--sp", "4"},
         "peabody render: error: unknown option '--sp'; did you mean '--spp'?\n"},
        {{"render", "x.env", "--sp", "4"}, "peabody render: error: unknown option '--sp'; did you mean '--spp'?\n"},
        {{"render", "x.env", "--sp=4", "-o", "x.png"},
         "peabody render: error: unknown option '--sp'; did you mean '--spp'?\n"},
        {{"render", "x.env", "--outptu", "x.png"},
         "peabody render: error: unknown option '--outptu'; did you mean '--output'?\n"},
        {{"check", "x.env", "--wrror"}, "peabody check: error: unknown option '--wrror'; did you mean '--werror'?\n"},
        {{"check", "x.env", "-x"}, "peabody check: error: unknown option '-x' (peabody check --help lists them)\n"},
        // An option inside an option group (posture's --time) is an option of the command.
        {{"posture", "x.env", "--figure", "arm", "--tme", "1"},
         "peabody posture: error: unknown option '--tme'; did you mean '--time'?\n"},
        {{"golden", "record", "--dir", "g", "--sp", "4"},
         "peabody golden record: error: unknown option '--sp'; did you mean '--spp'?\n"},
        {{"--verison"}, "peabody: error: unknown option '--verison'; did you mean '--version'?\n"},
        {{"check", "a.env", "b.env", "c.env"}, "peabody check: error: unexpected arguments 'b.env', 'c.env'\n"},
        {{"fmt", "a.env", "b.env"}, "peabody fmt: error: unexpected argument 'b.env'\n"},
    };
    for (const auto& [args, err] : cases) {
        const auto r = run_peabody(args);
        EXPECT_EQ(r.exit_code, 2) << err;
        EXPECT_EQ(r.err, err);
        EXPECT_EQ(r.out, "");
    }
}

// A group of options of which some must be given says so in peabody's words.
TEST(Cli, MissingMomentIsAskedFor) {
    const auto r = run_peabody({"posture", "x.env", "--figure", "arm"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err, "peabody posture: error: give the moment to capture: --time or -f,--frame\n");
}

namespace {

// The names and the choices of every option whose help shows a fixed set of
// values ("--progress TEXT:{auto,bar,json,none}=auto").
std::vector<std::pair<std::string, std::string>> choice_options(const std::string& help) {
    std::vector<std::pair<std::string, std::string>> found;
    std::istringstream in(help);
    for (std::string line; std::getline(in, line);) {
        const size_t dash = line.find_first_not_of(' ');
        const size_t open = line.find(":{"), close = line.find('}');
        if (dash == std::string::npos || line[dash] != '-' || open == std::string::npos || close < open) continue;
        if (line.compare(close + 1, 6, "[,...]") == 0) continue;  // a list of them (--aov), tested with render
        std::string names = line.substr(dash, line.find(' ', dash) - dash);
        found.emplace_back(names.substr(names.rfind(',') + 1), line.substr(open + 2, close - open - 2));
    }
    return found;
}

}  // namespace

// Every option with a fixed set of values, in every command, refuses another
// value the same way: the value and the known ones, the closest suggested.
TEST(Cli, UnknownChoicesAreNamedWithTheKnownOnes) {
    const auto r = run_peabody({"render", "--progress", "fancy"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err, "peabody render: error: --progress: unknown value 'fancy' (known: auto, bar, json, none)\n");
    EXPECT_EQ(run_peabody({"render", "x.env", "-o", "x.png", "--progress", "jsn"}).err,
              "peabody render: error: --progress: unknown value 'jsn' (known: auto, bar, json, none); did you mean "
              "'json'?\n");
    EXPECT_EQ(run_peabody({"completion", "zsh"}).err,
              "peabody completion: error: shell: unknown value 'zsh' (known: bash); did you mean 'bash'?\n");
    size_t checked = 0;
    for (const std::vector<std::string>& command : std::vector<std::vector<std::string>>{
             {"check"}, {"inspect"}, {"bps"}, {"render"}, {"contact-sheet"}, {"golden", "record"},
             {"golden", "check"}, {"relight"}, {"fmt"}, {"posture"}}) {
        std::vector<std::string> help_args = command;
        help_args.push_back("--help");
        const auto help = run_peabody(help_args);
        ASSERT_EQ(help.exit_code, 0) << help.err;
        std::string name = "peabody";
        for (const std::string& word : command) name += " " + word;
        for (const auto& [option, choices] : choice_options(help.out)) {
            std::vector<std::string> args = command;
            args.insert(args.end(), {option, "zzzz"});
            std::string known = choices;
            for (size_t at = 0; (at = known.find(',', at)) != std::string::npos; at += 2) known.replace(at, 1, ", ");
            const auto bad = run_peabody(args);
            EXPECT_EQ(bad.exit_code, 2) << name << " " << option;
            EXPECT_EQ(bad.err, fmt::format("{}: error: {}: unknown value 'zzzz' (known: {})\n", name, option, known));
            ++checked;
        }
    }
    EXPECT_GE(checked, 4u) << "render --progress, --falloff, --compression, golden record --falloff, ...";
    // A comma-separated list of them names the item refused.
    EXPECT_EQ(run_peabody({"render", "--aov", "Z,albdo"}).err,
              "peabody render: error: --aov: unknown layer 'albdo' (known: all, none, Z, N, albedo, ids, ambient, "
              "unlit, lights); did you mean 'albedo'?\n");
}

// check reads more than environments, and its help says so; the others read
// environments only.
TEST(Cli, CheckHelpNamesEveryFileItTakes) {
    const auto scene_line = [](const std::string& command) {
        const std::string help = run_peabody({command, "--help"}).out;
        const size_t at = help.find("\n  scene ");
        return at == std::string::npos ? std::string() : help.substr(at + 1, help.find('\n', at + 1) - at - 1);
    };
    const std::string check = scene_line("check");
    for (const char* kind : {".env", ".fig", ".post", ".mgp", ".pss", ".bps"}) EXPECT_NE(check.find(kind), std::string::npos) << check;
    EXPECT_NE(scene_line("inspect").find("The environment file (.env)"), std::string::npos);
}

// --spp is bounded by the limit spp, which --limit spp= may raise: its help
// says so rather than show the ceiling as if it were the bound.
TEST(Cli, SppHelpGivesTheLimit) {
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{"render", "--help"}, std::vector<std::string>{"golden", "record", "--help"}}) {
        const std::string help = run_peabody(args).out;
        const size_t at = help.find("\n  --spp ");
        ASSERT_NE(at, std::string::npos) << help;
        // The option's line and, when the names are long, its description's.
        const std::string line = help.substr(at + 1, help.find("\n  -", at + 1) - at - 1);
        EXPECT_NE(line.find("1 to the spp limit (65536 by default)"), std::string::npos) << line;
        EXPECT_EQ(line.find("16777216"), std::string::npos) << line;
    }
}
