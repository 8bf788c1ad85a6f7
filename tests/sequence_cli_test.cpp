// `peabody render` of sequences (docs/rendering.md "Sequences"): frames posed
// at f/fps, identical however they are split, resumable, interruptible.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <OpenImageIO/imagebuf.h>

#include "support/test_support.h"

namespace fs = std::filesystem;
using peabody::test::run_peabody;
using peabody::test::RunResult;
using peabody::test::TempDir;

namespace {

const std::string kShot = std::string(PEABODY_SCENES) + "/shot/shot.env";

std::string frame_name(const fs::path& dir, int frame, const char* ext = "exr") {
    char name[64];
    std::snprintf(name, sizeof name, "f.%04d.%s", frame, ext);
    return (dir / name).string();
}

// Every channel of an image as floats.
std::vector<float> pixels(const std::string& path) {
    OIIO::ImageBuf image(path);
    EXPECT_TRUE(image.read(0, 0, true, OIIO::TypeDesc::FLOAT)) << path << ": " << image.geterror();
    const OIIO::ImageSpec& spec = image.spec();
    std::vector<float> out(static_cast<size_t>(spec.width) * spec.height * spec.nchannels);
    image.get_pixels(OIIO::ROI::All(), OIIO::TypeDesc::FLOAT, out.data());
    return out;
}

OIIO::ImageSpec header(const std::string& path) {
    OIIO::ImageBuf image(path);
    image.read(0, 0, false);
    return image.spec();
}

RunResult render(const fs::path& dir, std::vector<std::string> extra, const std::string& scene = kShot) {
    std::vector<std::string> args = {"render", scene, "-o", (dir / "f.####.exr").string(), "--res", "48x27",
                                     "--spp", "2", "--float", "-q"};
    args.insert(args.end(), extra.begin(), extra.end());
    return run_peabody(args);
}

std::set<std::string> files_in(const fs::path& dir) {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
    return names;
}

}  // namespace

// A frame does not remember the frames before it: rendered alone (and on one
// thread) it is the same frame, pixel for pixel, as in a sequence.
TEST(Sequence, FrameAloneEqualsTheSameFrameInASequence) {
    TempDir seq, alone;
    RunResult a = render(seq.path(), {"--frames", "30-42:6", "-t", "2"});
    ASSERT_EQ(a.exit_code, 0) << a.err;
    RunResult b = render(alone.path(), {"--frame", "36", "-t", "1"});
    ASSERT_EQ(b.exit_code, 0) << b.err;
    EXPECT_EQ(files_in(alone.path()), std::set<std::string>{"f.0036.exr"});
    const std::vector<float> in_sequence = pixels(frame_name(seq.path(), 36)), single = pixels(frame_name(alone.path(), 36));
    ASSERT_FALSE(single.empty());
    EXPECT_TRUE(in_sequence == single);
    // Neighbouring frames do differ: the shot moves.
    EXPECT_FALSE(pixels(frame_name(seq.path(), 30)) == in_sequence);
    const OIIO::ImageSpec spec = header(frame_name(alone.path(), 36));
    EXPECT_EQ(spec.get_int_attribute("peabody:frame"), 36);
    EXPECT_EQ(spec.get_float_attribute("peabody:time"), 1.5f);  // 36 / 24
    EXPECT_EQ(spec.get_float_attribute("peabody:fps"), 24.0f);
}

// Frames 1-10 and 11-20 rendered by two processes are frames 1-20 of one.
TEST(Sequence, SplitAcrossProcessesEqualsOneRun) {
    TempDir whole, split;
    ASSERT_EQ(render(whole.path(), {"--frames", "1-20"}).exit_code, 0);
    ASSERT_EQ(render(split.path(), {"--frames", "1-10"}).exit_code, 0);
    ASSERT_EQ(render(split.path(), {"--frames", "11-20", "-t", "1"}).exit_code, 0);
    ASSERT_EQ(files_in(whole.path()), files_in(split.path()));
    ASSERT_EQ(files_in(whole.path()).size(), 20u);
    for (int f = 1; f <= 20; ++f)
        EXPECT_TRUE(pixels(frame_name(whole.path(), f)) == pixels(frame_name(split.path(), f))) << "frame " << f;
}

// The automatic camera frames the whole shot, so it too is the same however
// the frames are split.
TEST(Sequence, AutomaticCameraDoesNotDependOnTheFramesRendered) {
    TempDir a, b;
    const std::string scene = std::string(PEABODY_SCENES) + "/reference/motions.env";
    ASSERT_EQ(render(a.path(), {"--frames", "10,50"}, scene).exit_code, 0);
    ASSERT_EQ(render(b.path(), {"--frame", "50"}, scene).exit_code, 0);
    EXPECT_TRUE(pixels(frame_name(a.path(), 50)) == pixels(frame_name(b.path(), 50)));
    EXPECT_EQ(header(frame_name(b.path(), 50)).get_string_attribute("peabody:camera"), "auto");
}

// Without --frames: every frame the motions span at the frame rate. The shot
// runs 0 s to 4 s: frames 0 to 96 at 24 fps, 0 to 40 at 10 fps.
TEST(Sequence, DefaultIsTheMotionsSpan) {
    TempDir dir;
    RunResult r = run_peabody({"render", kShot, "-o", (dir.path() / "f.%04d.png").string(), "--res", "8x6", "--spp", "1",
                               "--fps", "10"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::set<std::string> files = files_in(dir.path());
    EXPECT_EQ(files.size(), 41u);
    EXPECT_TRUE(files.count("f.0000.png") && files.count("f.0040.png"));
    EXPECT_NE(r.out.find("rendered 41 frames of 41"), std::string::npos) << r.out;
}

TEST(Sequence, SceneWithoutMotionsIsOneFrame) {
    TempDir dir;
    RunResult r = run_peabody({"render", std::string(PEABODY_SCENES) + "/default.env", "-o",
                               (dir.path() / "still.####.png").string(), "--res", "8x6", "--spp", "1", "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(files_in(dir.path()), std::set<std::string>{"still.0001.png"});
}

TEST(Sequence, OneFileNameForManyFramesIsRefusedBeforeRendering) {
    TempDir dir;
    RunResult r = run_peabody({"render", kShot, "-o", (dir.path() / "shot.png").string(), "--frames", "1-3"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("names one file for 3 frames (1, 2, 3); put #### or %04d in it"), std::string::npos) << r.err;
    EXPECT_TRUE(files_in(dir.path()).empty());
    RunResult both = run_peabody({"render", kShot, "-o", (dir.path() / "f.####.png").string(), "--frames", "1-3", "-f", "2"});
    EXPECT_EQ(both.exit_code, 2);
    EXPECT_NE(both.err.find("give --frame (one frame) or --frames (a list), not both"), std::string::npos) << both.err;
    RunResult bad = run_peabody({"render", kShot, "-o", (dir.path() / "f.####.png").string(), "--frames", "1-3,9-x"});
    EXPECT_EQ(bad.exit_code, 2);
    EXPECT_NE(bad.err.find("--frames:1:7: error: "), std::string::npos) << bad.err;
    EXPECT_NE(bad.err.find("1-3,9-x\n      ^"), std::string::npos) << bad.err;
    EXPECT_TRUE(files_in(dir.path()).empty());
}

// --resume skips frames whose outputs are whole and renders the rest: a
// missing frame and a file that is not an image are rendered again, and the
// result is what an uninterrupted render writes.
TEST(Sequence, ResumeRendersOnlyWhatIsMissing) {
    TempDir dir, reference;
    ASSERT_EQ(render(reference.path(), {"--frames", "0-4"}).exit_code, 0);
    ASSERT_EQ(render(dir.path(), {"--frames", "0-4"}).exit_code, 0);
    fs::remove(frame_name(dir.path(), 2));
    std::ofstream(frame_name(dir.path(), 3)) << "not an image";
    RunResult r = render(dir.path(), {"--frames", "0-4", "--resume", "--progress", "json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::vector<std::string> statuses;
    std::istringstream lines(r.out);
    for (std::string line; std::getline(lines, line);) {
        nlohmann::json j = nlohmann::json::parse(line);
        statuses.push_back(std::to_string(j["frame"].get<int>()) + " " + j["status"].get<std::string>());
        EXPECT_EQ(j["total"], 5);
    }
    EXPECT_EQ(statuses, (std::vector<std::string>{"0 skipped", "1 skipped", "2 rendered", "3 rendered", "4 skipped"}));
    for (int f = 0; f <= 4; ++f)
        EXPECT_TRUE(pixels(frame_name(dir.path(), f)) == pixels(frame_name(reference.path(), f))) << "frame " << f;
}

TEST(Sequence, ProgressJsonIsOneObjectPerFrame) {
    TempDir dir;
    RunResult r = render(dir.path(), {"--frames", "4,2,9", "--progress", "json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::istringstream lines(r.out);
    std::vector<int> frames;
    for (std::string line; std::getline(lines, line);) {
        nlohmann::json j = nlohmann::json::parse(line);
        frames.push_back(j["frame"]);
        EXPECT_EQ(j["status"], "rendered");
        EXPECT_EQ(j["done"].get<size_t>(), frames.size());
        EXPECT_DOUBLE_EQ(j["time"].get<double>(), frames.back() / 24.0);
        EXPECT_EQ(j["outputs"][0], frame_name(dir.path(), frames.back()));
        EXPECT_GT(j["mrays_per_s"].get<double>(), 0);
    }
    EXPECT_EQ(frames, (std::vector<int>{4, 2, 9}));  // in the order asked
}

// An output that cannot be written does not stop the frame's other outputs,
// nor the other frames. The command says truthfully what it did: how many
// frames it rendered, which output it wrote for how many, and which it could
// not write for which frames; it exits 1.
TEST(Sequence, AnOutputNotWrittenIsReportedWithTheFramesOfTheOthers) {
    TempDir dir;
    std::ofstream(dir.path() / "blocker") << "a file where a folder should be";
    const std::string bad = (dir.path() / "blocker" / "f.####.png").string(), ok = (dir.path() / "ok.####.png").string();
    RunResult r = run_peabody({"render", kShot, "-o", bad, "-o", ok, "--frames", "0-2", "--res", "8x6", "--spp", "1"});
    EXPECT_EQ(r.exit_code, 1);
    // The other output of each frame is still written.
    EXPECT_EQ(files_in(dir.path()), (std::set<std::string>{"blocker", "ok.0000.png", "ok.0001.png", "ok.0002.png"}));
    std::string err;
    for (int f = 0; f <= 2; ++f)
        err += fmt::format("peabody render: error: frame {}: cannot write '{}': cannot create the folder '{}': Not a "
                           "directory\n",
                           f, frame_name(dir.path() / "blocker", f, "png"), (dir.path() / "blocker").string());
    err += "peabody render: error: " + bad + " not written for 3 of 3 frames: 0, 1, 2\n";
    EXPECT_EQ(r.err, err);
    EXPECT_EQ(r.out.rfind("rendered 3 frames of 3, 8x6, 1 spp, camera shot: ", 0), 0u) << r.out;
    EXPECT_NE(r.out.find("\nwrote " + ok + " for 3 of 3 frames\n"), std::string::npos) << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 2) << r.out;
}

// A frame's images record a fingerprint of the settings and of the scene's
// files: --resume renders again a frame rendered otherwise (another --spp,
// an edited scene or psurf), keeps one rendered the same way (at another
// thread count too), and what it writes is byte for byte what an
// uninterrupted render writes.
TEST(Sequence, ResumeRendersAgainWhatOtherSettingsOrFilesRendered) {
    TempDir dir, reference;
    const std::string scene = dir.write("box.env", R"(
figure box { segment a { psurf = "cube.pss"; site base->location = trans(0,0,0); } }
figure lamp { light bulb { site base->location = trans(0,0,0); } location = trans(50cm,300cm,400cm); }
motion out { figure = (figure)box; type = "figure"; starttime = 0sec; duration = 1sec; data = (trans(100cm,0cm,0cm)); }
)");
    const char* cube = "0 0 0  0 100 0  100 100 0  100 0 0\n0 0 100  0 100 100  100 100 100  100 0 100\n;;\n"
                       "1 2 3 4; 1 4 8 5; 3 7 8 4; 1 5 6 2; 5 8 7 6; 2 6 7 3;\n;;\n";
    dir.write("cube.pss", cube);
    const fs::path out = dir.path() / "out";
    auto statuses = [](const RunResult& r) {
        std::vector<std::string> s;
        std::istringstream lines(r.out);
        for (std::string line; std::getline(lines, line);) s.push_back(nlohmann::json::parse(line)["status"]);
        return s;
    };
    const std::vector<std::string> skipped{"skipped", "skipped"}, rendered{"rendered", "rendered"};
    const std::vector<std::string> resume{"--frames", "0-1", "--resume", "--progress", "json"};
    ASSERT_EQ(render(out, {"--frames", "0-1"}, scene).exit_code, 0);
    EXPECT_EQ(statuses(render(out, resume, scene)), skipped);
    // Another --spp (the last one given counts): rendered again, and again
    // back at the first one.
    std::vector<std::string> other_spp = resume;
    other_spp.insert(other_spp.end(), {"--spp", "1"});
    EXPECT_EQ(statuses(render(out, other_spp, scene)), rendered);
    EXPECT_EQ(statuses(render(out, resume, scene)), rendered);
    // The same settings on one thread: the same pixels, kept.
    std::vector<std::string> one_thread = resume;
    one_thread.insert(one_thread.end(), {"-t", "1"});
    EXPECT_EQ(statuses(render(out, one_thread, scene)), skipped);
    // The environment edited (the lamp moved), then a psurf edited.
    std::string text = peabody::test::read_text(scene);
    text.replace(text.find("50cm,300cm"), 10, "60cm,300cm");
    std::ofstream(scene) << text;
    EXPECT_EQ(statuses(render(out, resume, scene)), rendered);
    EXPECT_EQ(statuses(render(out, resume, scene)), skipped);
    std::string edited = cube;
    edited.replace(edited.find("100 100 100"), 11, "100 120 100");
    dir.write("cube.pss", edited);
    EXPECT_EQ(statuses(render(out, resume, scene)), rendered);
    // What --resume wrote equals an uninterrupted render of the same files.
    ASSERT_EQ(render(reference.path(), {"--frames", "0-1"}, scene).exit_code, 0);
    for (int f = 0; f <= 1; ++f)
        EXPECT_EQ(peabody::test::read_text(frame_name(out, f)), peabody::test::read_text(frame_name(reference.path(), f)))
            << "frame " << f;
}

// Layers are held only by OpenEXR: a PNG is the same file whatever --aov
// asks for, and --resume keeps it across --aov changes, while an EXR is
// rendered again for another list (it holds other layers).
TEST(Sequence, LayersAskedForChangeOnlyTheFilesThatHoldThem) {
    TempDir all, none;
    auto png = [](const fs::path& dir, const std::string& aovs, std::vector<std::string> extra = {}) {
        std::vector<std::string> args = {"render", kShot, "-o", (dir / "f.####.png").string(), "--res", "48x27",
                                         "--spp", "2", "--frames", "0-1", "-q", "--aov", aovs};
        args.insert(args.end(), extra.begin(), extra.end());
        return run_peabody(args);
    };
    ASSERT_EQ(png(all.path(), "all").exit_code, 0);
    ASSERT_EQ(png(none.path(), "none").exit_code, 0);
    for (int f = 0; f <= 1; ++f) {
        const std::string name = fmt::format("f.{:04d}.png", f);
        EXPECT_EQ(peabody::test::read_text((all.path() / name).string()),
                  peabody::test::read_text((none.path() / name).string()))
            << name;
    }
    const RunResult kept = png(all.path(), "Z,N", {"--resume", "--progress", "json"});
    ASSERT_EQ(kept.exit_code, 0) << kept.err;
    EXPECT_EQ(std::count(kept.out.begin(), kept.out.end(), '\n'), 2);
    EXPECT_EQ(kept.out.find("\"rendered\""), std::string::npos) << kept.out;

    TempDir exr;
    ASSERT_EQ(render(exr.path(), {"--frames", "0-1", "--aov", "all"}).exit_code, 0);
    const RunResult again = render(exr.path(), {"--frames", "0-1", "--aov", "Z", "--resume", "--progress", "json"});
    ASSERT_EQ(again.exit_code, 0) << again.err;
    EXPECT_EQ(again.out.find("\"skipped\""), std::string::npos) << again.out;
}

// Any format OpenImageIO writes is written whole: each output reads back at
// the frame's size (GIF once aborted inside OpenImageIO when handed the
// pixels as "the file's own formats").
TEST(Sequence, EveryDisplayFormatIsWrittenWhole) {
    TempDir dir;
    const std::vector<std::string> extensions = {"png", "jpg", "gif", "tif", "bmp", "tga", "ppm"};
    std::vector<std::string> args = {"render", kShot, "--res", "48x27", "--spp", "1", "-f", "3", "-q"};
    for (const std::string& e : extensions) args.insert(args.end(), {"-o", (dir.path() / ("f." + e)).string()});
    const RunResult r = run_peabody(args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const std::string& e : extensions) {
        const std::string path = (dir.path() / ("f." + e)).string();
        const OIIO::ImageSpec spec = header(path);
        EXPECT_EQ(spec.width, 48) << path;
        EXPECT_EQ(spec.height, 27) << path;
        EXPECT_EQ(pixels(path).size(), static_cast<size_t>(48 * 27 * spec.nchannels)) << path;
    }
}

// Each output's fingerprint is of what changes that file only, so a file's
// bytes never depend on the other outputs of the run: a PNG is the same file
// alone as beside an EXR, whatever --aov asks of the EXR; an EXR is the same
// alone as beside a PNG, whatever --view asks of the PNG. So farm chunks run
// with different -o lists agree, and --resume with only some of a run's
// outputs, or another --aov, keeps the files that still match.
TEST(Sequence, EachOutputsFingerprintIsOfWhatChangesThatFile) {
    // The shot's frames 0-1, small, into DIR/f.####.EXT for each of `exts`.
    auto run = [](const fs::path& dir, std::vector<std::string> exts, std::vector<std::string> extra) {
        std::vector<std::string> args = {"render", kShot, "--res", "48x27", "--spp", "2", "--frames", "0-1", "-q"};
        for (const std::string& ext : exts) args.insert(args.end(), {"-o", (dir / ("f.####." + ext)).string()});
        args.insert(args.end(), extra.begin(), extra.end());
        return run_peabody(args);
    };
    auto bytes = [](const fs::path& dir, int frame, const char* ext) {
        return peabody::test::read_text(frame_name(dir, frame, ext));
    };
    auto statuses = [](const RunResult& r) {
        std::vector<std::string> s;
        std::istringstream lines(r.out);
        for (std::string line; std::getline(lines, line);) s.push_back(nlohmann::json::parse(line)["status"]);
        return s;
    };
    const std::vector<std::string> skipped{"skipped", "skipped"}, rendered{"rendered", "rendered"};
    const std::vector<std::string> resume{"--resume", "--progress", "json"};
    // `a`, then `b`.
    auto with = [](std::vector<std::string> a, const std::vector<std::string>& b) {
        a.insert(a.end(), b.begin(), b.end());
        return a;
    };

    TempDir png_alone, exr_alone, both_all, both_none, both_z_raw;
    ASSERT_EQ(run(png_alone.path(), {"png"}, {}).exit_code, 0);
    ASSERT_EQ(run(exr_alone.path(), {"exr"}, {"--aov", "Z"}).exit_code, 0);
    ASSERT_EQ(run(both_all.path(), {"exr", "png"}, {"--aov", "all"}).exit_code, 0);
    ASSERT_EQ(run(both_none.path(), {"exr", "png"}, {"--aov", "none"}).exit_code, 0);
    ASSERT_EQ(run(both_z_raw.path(), {"exr", "png"}, {"--aov", "Z", "--view", "Raw"}).exit_code, 0);
    for (int f = 0; f <= 1; ++f) {
        // The PNG: alone, beside an EXR of every layer, beside one of none.
        const std::string png = bytes(png_alone.path(), f, "png");
        EXPECT_TRUE(png == bytes(both_all.path(), f, "png")) << "frame " << f;
        EXPECT_TRUE(png == bytes(both_none.path(), f, "png")) << "frame " << f;
        // The EXR of Z: alone and beside a PNG of another view.
        EXPECT_TRUE(bytes(exr_alone.path(), f, "exr") == bytes(both_z_raw.path(), f, "exr")) << "frame " << f;
    }
    // What changes a file still does: the comparisons above can fail.
    EXPECT_FALSE(bytes(both_z_raw.path(), 0, "png") == bytes(both_all.path(), 0, "png")) << "--view Raw";
    EXPECT_FALSE(bytes(both_z_raw.path(), 0, "exr") == bytes(both_all.path(), 0, "exr")) << "--aov Z";

    // After an EXR and PNG run, each output alone is kept by --resume.
    const fs::path dir = both_all.path();
    EXPECT_EQ(statuses(run(dir, {"png"}, resume)), skipped);
    EXPECT_EQ(statuses(run(dir, {"exr"}, with(resume, {"--aov", "all"}))), skipped);
    // Another --aov renders the EXRs again and rewrites the PNGs as they
    // were; the PNGs alone are then kept whatever --aov says, and both
    // under the new one.
    const std::string png_before = bytes(dir, 0, "png");
    EXPECT_EQ(statuses(run(dir, {"exr", "png"}, with(resume, {"--aov", "N"}))), rendered);
    EXPECT_TRUE(bytes(dir, 0, "png") == png_before);
    EXPECT_EQ(statuses(run(dir, {"png"}, with(resume, {"--aov", "albedo"}))), skipped);
    EXPECT_EQ(statuses(run(dir, {"exr", "png"}, with(resume, {"--aov", "N"}))), skipped);
    // Another --view keeps the EXRs and renders the PNGs again.
    EXPECT_EQ(statuses(run(dir, {"exr"}, with(resume, {"--aov", "N", "--view", "Raw"}))), skipped);
    EXPECT_EQ(statuses(run(dir, {"png"}, with(resume, {"--view", "Raw"}))), rendered);
}

// A frame damaged after it was written, under its final name (a copy that
// broke off, a disk that flipped a bit, a frame from another render copied
// over it), is rendered again by --resume: each image records a digest of
// its pixels as stored, and --resume decodes it whole and compares. The
// sequence then ends byte-identical to an uninterrupted render.
TEST(Sequence, ResumeRendersAgainFramesDamagedAfterTheyWereWritten) {
    TempDir dir, reference, other;
    auto run = [](const fs::path& out, std::vector<std::string> extra) {
        // Uncompressed EXRs: a changed byte there decodes without an error.
        std::vector<std::string> args = {"render", kShot, "-o", (out / "f.####.exr").string(), "-o",
                                         (out / "f.####.png").string(), "--res", "48x27", "--spp", "2",
                                         "--compression", "none", "--frames", "0-7"};
        args.insert(args.end(), extra.begin(), extra.end());
        return run_peabody(args);
    };
    ASSERT_EQ(run(reference.path(), {"-q"}).exit_code, 0);
    ASSERT_EQ(run(dir.path(), {"-q"}).exit_code, 0);
    auto cut_to_half = [](const std::string& path) { fs::resize_file(path, fs::file_size(path) / 2); };
    // Flips the lowest bit of the byte at offset `at`.
    auto flip_byte = [](const std::string& path, size_t at) {
        std::string bytes = peabody::test::read_text(path);
        bytes[at] = static_cast<char>(bytes[at] ^ 0x01);
        std::ofstream(path, std::ios::binary) << bytes;
    };
    cut_to_half(frame_name(dir.path(), 1, "exr"));
    cut_to_half(frame_name(dir.path(), 2, "png"));
    // Frame 3's EXR rendered at another resolution, copied over it.
    ASSERT_EQ(run_peabody({"render", kShot, "-o", (other.path() / "f.####.exr").string(), "--res", "24x14", "--spp",
                           "2", "--compression", "none", "--frame", "3", "-q"})
                  .exit_code,
              0);
    fs::copy_file(frame_name(other.path(), 3, "exr"), frame_name(dir.path(), 3, "exr"),
                  fs::copy_options::overwrite_existing);
    // The last byte of an uncompressed EXR is a pixel's last channel: the
    // file still decodes, to another value.
    flip_byte(frame_name(dir.path(), 4, "exr"), fs::file_size(frame_name(dir.path(), 4, "exr")) - 1);
    {
        OIIO::ImageBuf changed(frame_name(dir.path(), 4, "exr"));
        ASSERT_TRUE(changed.read(0, 0, true, OIIO::TypeDesc::FLOAT)) << "the changed EXR must still decode";
    }
    // A byte of a PNG's compressed pixels (the tenth after IDAT).
    const size_t idat = peabody::test::read_text(frame_name(dir.path(), 5, "png")).find("IDAT");
    ASSERT_NE(idat, std::string::npos);
    flip_byte(frame_name(dir.path(), 5, "png"), idat + 10);
    // Frame 6: frame 0's files copied under its names, whole and of the
    // same settings, but another frame's picture.
    for (const char* ext : {"exr", "png"})
        fs::copy_file(frame_name(dir.path(), 0, ext), frame_name(dir.path(), 6, ext),
                      fs::copy_options::overwrite_existing);
    // Frame 7: a light's colour in the metadata changed, "color":[1 -> [3,
    // what relight would scale the layers by; the pixels are untouched.
    for (const char* ext : {"exr", "png"}) {
        const std::string path = frame_name(dir.path(), 7, ext);
        std::string bytes = peabody::test::read_text(path);
        const size_t color = bytes.find("\"color\":[");
        ASSERT_NE(color, std::string::npos) << ext;
        bytes[color + 9] = static_cast<char>(bytes[color + 9] ^ 0x02);
        std::ofstream(path, std::ios::binary) << bytes;
    }

    const RunResult r = run(dir.path(), {"--resume", "--progress", "json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::vector<std::string> statuses;
    std::istringstream lines(r.out);
    for (std::string line; std::getline(lines, line);) {
        const nlohmann::json j = nlohmann::json::parse(line);
        statuses.push_back(std::to_string(j["frame"].get<int>()) + " " + j["status"].get<std::string>());
    }
    EXPECT_EQ(statuses, (std::vector<std::string>{"0 skipped", "1 rendered", "2 rendered", "3 rendered", "4 rendered",
                                                  "5 rendered", "6 rendered", "7 rendered"}));
    for (int f = 0; f <= 7; ++f)
        for (const char* ext : {"exr", "png"})
            EXPECT_TRUE(peabody::test::read_text(frame_name(dir.path(), f, ext)) ==
                        peabody::test::read_text(frame_name(reference.path(), f, ext)))
                << "frame " << f << " " << ext << " differs from an uninterrupted render's";
}

TEST(Sequence, ResumingOneFrameSaysItWasSkipped) {
    TempDir dir;
    const std::string exr = (dir.path() / "f.0002.exr").string(), png = (dir.path() / "f.0002.png").string();
    const std::vector<std::string> args = {"render", kShot, "-o", (dir.path() / "f.####.exr").string(), "-o",
                                           (dir.path() / "f.####.png").string(), "--res", "32x18", "--spp", "1",
                                           "--frame", "2", "--resume"};
    ASSERT_EQ(run_peabody(args).exit_code, 0);
    const RunResult again = run_peabody(args);
    EXPECT_EQ(again.exit_code, 0);
    EXPECT_EQ(again.out, "skipped " + exr + ": already written (--resume)\nskipped " + png +
                             ": already written (--resume)\n");
}

// SIGTERM (and SIGINT) mid-sequence: the render stops, leaves only whole
// frames under their final names and no temporary file, and exits 128 + 15;
// --resume then completes the shot.
TEST(Sequence, TerminatedRenderLeavesOnlyWholeFramesAndResumes) {
    for (int sig : {SIGTERM, SIGINT}) {
        TempDir dir;
        const std::string pattern = (dir.path() / "f.####.exr").string();
        // Stopped by the test hook before frame 2 (src/render/fault_point.h),
        // so the signal lands there exactly, however fast the machine.
        peabody::test::PeabodyProcess p({"render", kShot, "-o", pattern, "--res", "160x90", "--spp", "8", "--frames",
                                         "0-40", "-q"},
                                        {}, {"PEABODY_TEST_STOP_AT=before-frame:2"});
        ASSERT_TRUE(p.wait_until_stopped(120)) << "never reached frame 2";
        p.signal(sig);
        p.signal(SIGCONT);
        const RunResult stopped = p.wait(120);
        EXPECT_EQ(stopped.exit_code, 128 + sig) << stopped.err;
        EXPECT_EQ(stopped.err, fmt::format("peabody render: interrupted by signal {} after 2 of 41 frames; no partial "
                                           "image was written (--resume continues)\n",
                                           sig));
        const std::set<std::string> left = files_in(dir.path());
        EXPECT_EQ(left, (std::set<std::string>{"f.0000.exr", "f.0001.exr"}));
        for (const std::string& name : left) EXPECT_FALSE(pixels((dir.path() / name).string()).empty()) << name;
        if (sig == SIGINT) continue;  // resuming once is enough
        RunResult resumed = run_peabody({"render", kShot, "-o", pattern, "--res", "160x90", "--spp", "8", "--frames",
                                         "0-40", "--resume", "--progress", "json"});
        ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
        EXPECT_EQ(files_in(dir.path()).size(), 41u);
        size_t skipped = 0;
        std::istringstream lines(resumed.out);
        for (std::string line; std::getline(lines, line);) skipped += nlohmann::json::parse(line)["status"] == "skipped";
        EXPECT_EQ(skipped, 2u);
    }
}

// inspect --time: the pose at that time. The key light warms from (1, 0.95,
// 0.85) to (1, 0.55, 0.3) at constant speed over [1 s, 4 s]: at 2.5 s it is
// halfway, (1, 0.75, 0.575).
TEST(Sequence, InspectAtATime) {
    RunResult r = run_peabody({"inspect", kShot, "--json", "--time", "2.5"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["time"], 2.5);
    bool found = false;
    for (const auto& l : j["lights"])
        if (l["figure"] == "key_light") {
            found = true;
            EXPECT_NEAR(l["color"][0].get<double>(), 1, 1e-9);
            EXPECT_NEAR(l["color"][1].get<double>(), 0.75, 1e-9);
            EXPECT_NEAR(l["color"][2].get<double>(), 0.575, 1e-9);
        }
    EXPECT_TRUE(found);
    // The drawer starts 30 cm open and closes over [1 s, 2 s] under
    // "accelerate": at frame 36 (1.5 s) s = 0.25, so 22.5 cm.
    RunResult f = run_peabody({"inspect", kShot, "--json", "--frame", "36"});
    ASSERT_EQ(f.exit_code, 0) << f.err;
    nlohmann::json k = nlohmann::json::parse(f.out);
    EXPECT_EQ(k["frame"], 36);
    // The desk's drawer joint, which must be there (a renamed figure or joint
    // fails here rather than skipping the check).
    auto drawer = [](const nlohmann::json& scene) -> nlohmann::json {
        for (const auto& fig : scene["figures"])
            if (fig["name"] == "desk")
                for (const auto& joint : fig["joints"])
                    if (joint["name"] == "slide") return joint;
        return nullptr;
    };
    const nlohmann::json at_36 = drawer(k);
    ASSERT_TRUE(at_36.is_object()) << "no joint desk.slide in " << kShot;
    EXPECT_NEAR(at_36["displacement"][0].get<double>(), 22.5, 1e-9);
    // Without a time: the description as written.
    nlohmann::json still = nlohmann::json::parse(run_peabody({"inspect", kShot, "--json"}).out);
    EXPECT_FALSE(still.contains("time"));
    const nlohmann::json as_written = drawer(still);
    ASSERT_TRUE(as_written.is_object()) << "no joint desk.slide in " << kShot;
    EXPECT_NEAR(as_written["displacement"][0].get<double>(), 30, 1e-9);
}

// "nan" passes a numeric range check (every comparison with it is false), so
// it is refused by name.
TEST(Sequence, NotANumberIsRefusedForTimesAndRates) {
    TempDir dir;
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{"inspect", kShot, "--time", "nan"},
          std::vector<std::string>{"render", kShot, "-o", (dir.path() / "f.####.png").string(), "--fps", "nan"},
          std::vector<std::string>{"render", kShot, "-o", (dir.path() / "f.####.png").string(), "--fov", "NaN"}}) {
        RunResult r = run_peabody(args);
        EXPECT_EQ(r.exit_code, 2) << args[2] << " " << args.back();
        EXPECT_NE(r.err.find(": expected a number from "), std::string::npos) << r.err;
        EXPECT_NE(r.err.find(", not '" + args.back() + "'\n"), std::string::npos) << r.err;
    }
    EXPECT_TRUE(files_in(dir.path()).empty());
}

// Under --progress json, stdout is JSON only, for one frame as for many.
TEST(Sequence, ProgressJsonForOneFrameIsJsonOnly) {
    TempDir dir;
    RunResult r = render(dir.path(), {"--frame", "5", "--progress", "json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::istringstream lines(r.out);
    size_t count = 0;
    for (std::string line; std::getline(lines, line); ++count) EXPECT_TRUE(nlohmann::json::accept(line)) << line;
    EXPECT_EQ(count, 1u) << r.out;
}

TEST(Sequence, InspectTimeNeedsANumberAndFpsNeedsAFrame) {
    RunResult text = run_peabody({"inspect", kShot, "--time", "abc"});
    EXPECT_EQ(text.exit_code, 2);
    EXPECT_EQ(text.err, "peabody inspect: error: --time: expected a number from -1000000000 to 1000000000, not 'abc'\n");
    RunResult fps = run_peabody({"inspect", kShot, "--fps", "30"});
    EXPECT_EQ(fps.exit_code, 2);
    EXPECT_NE(fps.err.find("--fps requires --frame"), std::string::npos) << fps.err;
}

// A shot longer than the frames the automatic camera samples: the view still
// does not depend on which frames a run renders (frame 239 alone, and after
// frame 0, of a 2401-frame span).
TEST(Sequence, AutomaticCameraOfALongShotIsTheSameForEveryRun) {
    TempDir dir, alone, pair;
    const std::string scene = dir.write("long.env", R"(
figure box { segment a { psurf = "cube.pss"; site base->location = trans(0,0,0); } }
figure lamp { light bulb { site base->location = trans(0,0,0); } location = trans(50cm,300cm,400cm); }
motion out { figure = (figure)box; type = "figure"; starttime = 0sec; duration = 100sec; data = (trans(10000cm,0cm,0cm)); }
motion back { figure = (figure)box; type = "figure"; starttime = 10sec; duration = 0sec; data = (trans(0cm,0cm,0cm)); }
)");
    const std::string include = "-I" + std::string(PEABODY_SCENES) + "/reference";
    ASSERT_EQ(render(alone.path(), {"--frames", "239", include}, scene).exit_code, 0);
    ASSERT_EQ(render(pair.path(), {"--frames", "0,239", include}, scene).exit_code, 0);
    EXPECT_TRUE(pixels(frame_name(alone.path(), 239)) == pixels(frame_name(pair.path(), 239)));
}

// inspect --json lists a path's n generated samples (A.3.3) in world
// placement: the spline runs through the pnt sites at their times, so with
// 31 samples over t = 0..1 samples 0, 15 and 30 are pnt0, pnt2 and pnt4 of
// scenes/reference/path.env (route at the origin). Cameras name their window.
TEST(Sequence, InspectShowsPathSamplesAndCameraWindows) {
    RunResult r = run_peabody({"inspect", std::string(PEABODY_SCENES) + "/reference/path.env", "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    const nlohmann::json& path = j["figures"][0]["segments"][0]["path"];
    ASSERT_EQ(path["generated"].size(), 31u);
    auto translation = [&](size_t k) {
        const nlohmann::json& m = path["generated"][k];
        return std::vector<double>{m[12].get<double>(), m[13].get<double>(), m[14].get<double>()};
    };
    const std::vector<std::vector<double>> want = {{0, 0, 0}, {45, 62, -86}, {136, 62, 75}};
    const size_t at[] = {0, 15, 30};
    for (size_t i = 0; i < 3; ++i)
        for (size_t c = 0; c < 3; ++c) EXPECT_NEAR(translation(at[i])[c], want[i][c], 1e-9) << "sample " << at[i];
    const nlohmann::json shot = nlohmann::json::parse(run_peabody({"inspect", kShot, "--json"}).out);
    EXPECT_EQ(shot["cameras"][0]["name"], "shot");
    EXPECT_EQ(shot["cameras"][0]["window"], "main");
}

// --progress bar draws frame n/N on stderr even when it is not a terminal.
TEST(Sequence, ProgressBarWhenAsked) {
    TempDir dir;
    RunResult r = render(dir.path(), {"--frames", "0-2", "--progress", "bar"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("frame 3/3 (2)"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("ETA"), std::string::npos) << r.err;
    // Not asked and not on a terminal: nothing per frame.
    RunResult quiet = render(dir.path(), {"--frames", "0-2"});
    EXPECT_EQ(quiet.err.find("frame 1/3"), std::string::npos) << quiet.err;
}
