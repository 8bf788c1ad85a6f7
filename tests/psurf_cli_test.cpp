// A psurf file given to the commands on its own (docs/language.md
// "Checking"): `peabody check FILE.pss` reads and checks it as a segment's
// psurf would be, `peabody bps` warns as check does, and `peabody fmt`,
// which formats the language, refuses a psurf in one line.
#include <gtest/gtest.h>

#include <filesystem>

#include "support/test_support.h"

namespace fs = std::filesystem;
using peabody::test::run_peabody;
using peabody::test::RunResult;
using peabody::test::TempDir;

namespace {

// A unit square, then a face that walks the edge 1-2 a third time and has
// no area (its line is the file's 6th).
const char* kDegenerate =
    "{ a square }\n"
    "0 0 0  1 0 0  1 1 0  0 1 0\n"
    ";;\n"
    "1 2 3 4;\n"
    "{ no area }\n"
    "1 2 1;\n"
    ";;\n";

std::string degenerate_warnings(const std::string& pss) {
    return pss +
           ":6:1: warning: edge 1-2 is walked 3 times, by faces 1 and 2; an edge should be in at most two faces and "
           "walked at most twice (A.4.5)\n1 2 1;\n^\n" +
           pss + ":6:1: warning: face 2 has zero area (collinear or repeated vertices, or parts turning opposite ways whose areas cancel); its normal is undefined\n1 2 1;\n^\n";
}

}  // namespace

TEST(PsurfCommands, CheckReadsAPsurfOnItsOwnWithWarningsAtTheFaceLine) {
    TempDir dir;
    const std::string pss = dir.write("odd.pss", kDegenerate);
    const RunResult r = run_peabody({"check", pss});
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_EQ(r.err, degenerate_warnings(pss));
    EXPECT_EQ(r.out, pss + ": psurf, 4 nodes, 2 faces; 0 errors, 2 warnings\n");
    // --werror: the warnings fail the check, the summary on standard error.
    const RunResult strict = run_peabody({"check", "--werror", pss});
    EXPECT_EQ(strict.exit_code, 2);
    EXPECT_EQ(strict.err, degenerate_warnings(pss) + pss + ": psurf, 4 nodes, 2 faces; 0 errors, 2 warnings\n");
}

TEST(PsurfCommands, CheckNamesAFaceThatCrossesItselfAtItsLine) {
    // Face 1 is a square; face 2, on line 5, an uneven bow tie whose edges
    // 5-6 and 7-8 cross at (4/3, 2/3).
    TempDir dir;
    const std::string pss = dir.write("tie.pss",
                                      "0 0 0  1 0 0  1 1 0  0 1 0\n"
                                      "0 0 1  4 2 1  4 0 1  0 1 1\n"
                                      ";;\n"
                                      "1 2 3 4;\n"
                                      "5 6 7 8;\n"
                                      ";;\n");
    const RunResult r = run_peabody({"check", pss});
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_EQ(r.err, pss +
                         ":5:1: warning: the outline of face 2 crosses itself (edges 5-6 and 7-8 cross); a face should "
                         "be a simple polygon: it is drawn filled where its outline winds around, as with the "
                         "nonzero rule\n5 6 7 8;\n^\n");
    EXPECT_EQ(r.out, pss + ": psurf, 8 nodes, 2 faces; 0 errors, 1 warning\n");
}

TEST(PsurfCommands, CheckOfABrokenPsurfIsOneError) {
    TempDir dir;
    // Face 1 names node 5 of 4.
    const std::string pss = dir.write("broken.pss", "0 0 0  1 0 0  1 1 0  0 1 0\n;;\n1 2 5;\n;;\n");
    const RunResult r = run_peabody({"check", pss});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.out, "");
    // One positioned error (no cascade of language errors), then the summary.
    EXPECT_EQ(r.err, pss + ":3:5: error: face index 5 is out of range: the psurf has 4 nodes\n1 2 5;\n    ^\n" + pss +
                         ": psurf not read; 1 error, 0 warnings\n");
}

TEST(PsurfCommands, CheckOfABpsNamesTheFileForItsWarnings) {
    TempDir dir;
    const std::string pss = dir.write("odd.pss", kDegenerate);
    const std::string bps = (dir.path() / "odd.bps").string();
    ASSERT_EQ(run_peabody({"bps", pss, bps, "-q"}).exit_code, 0);
    const RunResult r = run_peabody({"check", bps});
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_EQ(r.err, bps +
                         ": warning: edge 1-2 is walked 3 times, by faces 1 and 2; an edge should be in at most two "
                         "faces and walked at most twice (A.4.5)\n" +
                         bps + ": warning: face 2 has zero area (collinear or repeated vertices, or parts turning opposite ways whose areas cancel); its normal is undefined\n");
    EXPECT_EQ(r.out, bps + ": psurf, 4 nodes, 2 faces; 0 errors, 2 warnings\n");
}

TEST(PsurfCommands, BpsWarnsAsCheckDoes) {
    TempDir dir;
    const std::string pss = dir.write("odd.pss", kDegenerate);
    const std::string bps = (dir.path() / "odd.bps").string();
    const RunResult r = run_peabody({"bps", pss, bps});
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_EQ(r.err, degenerate_warnings(pss));
    EXPECT_EQ(r.out, "wrote " + bps + " (4 nodes, 2 faces)\n");
    EXPECT_TRUE(fs::exists(bps));
}

TEST(PsurfCommands, FmtRefusesAPsurfInOneLine) {
    TempDir dir;
    const std::string pss = dir.write("odd.pss", kDegenerate);
    const RunResult r = run_peabody({"fmt", pss});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.out, "");
    EXPECT_EQ(r.err, pss + ": error: '" + pss +
                         "' is a psurf (polygon) file, not peabody language: fmt formats .env, .fig, .post and .mgp "
                         "files (peabody check " + pss + " checks a psurf)\n");
}
