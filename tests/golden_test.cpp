// The project's own golden-image tests, run the way a user runs theirs: each
// folder golden/NAME/ (a manifest.json and its reference frames, written by
// `peabody golden record` through scripts/update-golden only) is checked by
// `peabody golden check --dir golden/NAME`, which renders the frames again
// with the manifest's settings and compares them under its three
// thresholds (docs/golden.md says why they are what they are). A failing
// folder leaves its HTML report, with reference, new render and difference
// side by side, in the build tree's golden-report/NAME/.
//
// Nothing here writes under golden/: a test that could rewrite its own
// expectation would pass whatever the renderer did.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "support/test_support.h"

namespace fs = std::filesystem;
using peabody::test::read_text;
using peabody::test::run_peabody;

namespace {

fs::path golden_dir() { return PEABODY_GOLDEN; }
fs::path report_dir() { return fs::path(PEABODY_EXE).parent_path() / "golden-report"; }

// Every folder of golden/ but poses/ (text goldens, tests/pose_golden_test.cpp).
std::vector<std::string> golden_folders() {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(golden_dir()))
        if (entry.is_directory() && entry.path().filename() != "poses") names.push_back(entry.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
}

nlohmann::json manifest_of(const std::string& name) {
    return nlohmann::json::parse(read_text(golden_dir() / name / "manifest.json"));
}

class Golden : public ::testing::TestWithParam<std::string> {};

TEST_P(Golden, Check) {
    const std::string& name = GetParam();
    const fs::path report = report_dir() / name;
    const peabody::test::RunResult r =
        run_peabody({"golden", "check", "--dir", (golden_dir() / name).string(), "--report", report.string()});
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err << "The report, with the render and difference images, is "
                              << (report / "index.html").string()
                              << ". If the change is intended, look at it and run scripts/update-golden " << name;
    // A golden scene checks clean; a warning now means it no longer says what
    // its reference shows.
    EXPECT_EQ(r.err, "") << "golden/" << name << "'s scene renders with warnings";
    EXPECT_NE(r.out.find("all "), std::string::npos) << r.out;
    EXPECT_TRUE(fs::exists(report / "index.html"));
}

INSTANTIATE_TEST_SUITE_P(Folders, Golden, ::testing::ValuesIn(golden_folders()),
                         [](const ::testing::TestParamInfo<std::string>& param) { return param.param; });

TEST(GoldenFolders, EachHasAManifestAndItsFrames) {
    const std::vector<std::string> names = golden_folders();
    EXPECT_FALSE(names.empty()) << golden_dir().string() << " has no golden folder";
    for (const std::string& name : names) {
        const fs::path dir = golden_dir() / name;
        ASSERT_TRUE(fs::exists(dir / "manifest.json")) << dir.string() << " has no manifest.json";
        const nlohmann::json m = manifest_of(name);
        EXPECT_TRUE(fs::exists(dir / m["scene"].get<std::string>())) << name << ": no scene " << m["scene"];
        // Exactly the manifest and the frames it lists ("7", "1-3,9"), named
        // frame.NNNN.exr: a stray reference is compared with nothing.
        std::set<std::string> expected{"manifest.json"}, found;
        std::stringstream list(m["frames"].get<std::string>());
        for (std::string item; std::getline(list, item, ',');) {
            const size_t dash = item.find('-', 1);
            const int first = std::stoi(item.substr(0, dash)), last = dash == std::string::npos ? first : std::stoi(item.substr(dash + 1));
            for (int f = first; f <= last; ++f) expected.insert(fmt::format("frame.{:04d}.exr", f));
        }
        EXPECT_EQ(m["files"], "frame.####.exr");
        for (const auto& entry : fs::directory_iterator(dir)) found.insert(entry.path().filename().string());
        EXPECT_EQ(found, expected) << name;
    }
}

// A golden scene without a folder would never be compared.
TEST(GoldenFolders, EveryGoldenSceneIsChecked) {
    std::set<fs::path> checked;
    for (const std::string& name : golden_folders())
        checked.insert(fs::weakly_canonical(golden_dir() / name / manifest_of(name)["scene"].get<std::string>()));
    for (const auto& entry : fs::directory_iterator(fs::path(PEABODY_SCENES) / "golden"))
        if (entry.path().extension() == ".env") {
            EXPECT_TRUE(checked.count(fs::weakly_canonical(entry.path())))
                << "scenes/golden/" << entry.path().filename().string() << " has no folder under golden/";
        }
}

}  // namespace
