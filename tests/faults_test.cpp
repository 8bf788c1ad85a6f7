// Faults during a render, as a farm meets them: a process killed mid-frame
// (SIGKILL: no chance to clean up; SIGTERM: a clean stop), resumed with
// --resume, must end byte-identical to a render never interrupted; the thread
// count must not change a byte; a full disk or a read-only folder gives an
// error per frame, a non-zero exit and no partial file under an output name;
// an exception in one frame's update fails that frame and no other.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <thread>

#include "support/test_support.h"

namespace fs = std::filesystem;
using peabody::test::PeabodyProcess;
using peabody::test::read_text;
using peabody::test::RunResult;
using peabody::test::run_peabody;
using peabody::test::TempDir;

namespace {

const std::string kShot = std::string(PEABODY_SCENES) + "/shot/shot.env";

// Frames 0-9 of the demo shot, big enough (about 0.1 s a frame in Release,
// more under sanitizers) that a signal lands mid-frame, into DIR/f.####.exr
// and DIR/f.####.png.
std::vector<std::string> shot_args(const fs::path& dir, const std::vector<std::string>& more = {}) {
    std::vector<std::string> args = {"render", kShot, "-o", (dir / "f.####.exr").string(), "-o",
                                     (dir / "f.####.png").string(), "--res", "240x135", "--spp", "6",
                                     "--frames", "0-9", "-q"};
    args.insert(args.end(), more.begin(), more.end());
    return args;
}

std::map<std::string, std::string> files_in(const fs::path& dir) {
    std::map<std::string, std::string> out;
    if (!fs::exists(dir)) return out;
    for (const auto& e : fs::directory_iterator(dir)) out[e.path().filename().string()] = read_text(e.path().string());
    return out;
}

std::set<std::string> names_of(const std::map<std::string, std::string>& files) {
    std::set<std::string> out;
    for (const auto& [name, bytes] : files) out.insert(name);
    return out;
}

bool is_output_name(const std::string& name) { return std::regex_match(name, std::regex(R"(f\.\d{4}\.(exr|png))")); }

class Faults : public ::testing::Test {
protected:
    // The uninterrupted render every other run must equal, byte for byte.
    static void SetUpTestSuite() {
        reference_dir_ = new TempDir;
        RunResult r = run_peabody(shot_args(reference_dir_->path(), {"-t", "2"}));
        ASSERT_EQ(r.exit_code, 0) << r.err;
        reference_ = new std::map<std::string, std::string>(files_in(reference_dir_->path()));
        ASSERT_EQ(reference_->size(), 20u);
    }
    static void TearDownTestSuite() {
        delete reference_;
        delete reference_dir_;
    }

    // Starts the shot into `dir` with the test hook that stops it at `point`
    // of frame 3 (src/render/fault_point.h), waits until it has stopped
    // there, signals `sig`, lets it go on (SIGCONT: a stopped process does
    // not handle SIGTERM) and waits for its end. The signal lands exactly
    // at the point, however fast the machine.
    static RunResult interrupt_at(const fs::path& dir, const std::string& point, int sig) {
        PeabodyProcess p(shot_args(dir, {"-t", "2"}), {}, {"PEABODY_TEST_STOP_AT=" + point + ":3"});
        EXPECT_TRUE(p.wait_until_stopped(120)) << "never reached " << point << " of frame 3";
        p.signal(sig);
        p.signal(SIGCONT);
        return p.wait(120);
    }

    static std::set<std::string> temporaries_in(const fs::path& dir) {
        std::set<std::string> out;
        for (const auto& [name, bytes] : files_in(dir))
            if (!is_output_name(name)) out.insert(name);
        return out;
    }

    static std::set<std::string> outputs_in(const fs::path& dir) {
        std::set<std::string> out;
        for (const auto& [name, bytes] : files_in(dir))
            if (is_output_name(name)) out.insert(name);
        return out;
    }

    // Frames 0 to 2, both outputs: what stands when frame 3 was stopped.
    static std::set<std::string> first_three_frames() {
        std::set<std::string> out;
        for (int f = 0; f <= 2; ++f)
            for (const char* ext : {"exr", "png"}) out.insert(fmt::format("f.{:04d}.{}", f, ext));
        return out;
    }

    // After the interruption: whatever stands under an output name is
    // already the reference's bytes; anything else is a hidden temporary.
    static void expect_only_whole_frames(const fs::path& dir) {
        for (const auto& [name, bytes] : files_in(dir)) {
            if (is_output_name(name)) {
                ASSERT_TRUE(reference_->count(name)) << name;
                EXPECT_TRUE(bytes == reference_->at(name)) << name << " differs from the uninterrupted render";
            } else {
                EXPECT_TRUE(std::regex_match(name, std::regex(R"(\.f\.\d{4}\.(exr|png)\..+\.\d+\.tmp)"))) << name;
            }
        }
    }

    static void expect_identical_to_reference(const fs::path& dir) {
        const std::map<std::string, std::string> got = files_in(dir);
        EXPECT_EQ(names_of(got), names_of(*reference_));
        for (const auto& [name, bytes] : got) {
            if (reference_->count(name)) {
                EXPECT_TRUE(bytes == reference_->at(name)) << name << " differs";
            }
        }
    }

    static TempDir* reference_dir_;
    static std::map<std::string, std::string>* reference_;
};
TempDir* Faults::reference_dir_ = nullptr;
std::map<std::string, std::string>* Faults::reference_ = nullptr;

// SIGKILL (no chance to clean up) at each point of frame 3: before it, with
// its first output's temporary file open and holding only its header, and
// with that file whole but not yet renamed. Frames 0 to 2 stand whole;
// nothing stands under frame 3's names; a kill during a write leaves its
// temporary, which --resume removes (this host's, of a dead process; never
// another host's: a farm shares the folder) before it renders what is
// missing, and the folder ends byte-identical to the uninterrupted render.
class KilledAt : public Faults, public ::testing::WithParamInterface<const char*> {};


// The fault points' variable with a typo would stop nothing, and the test
// using it would pass without testing anything: the render refuses it.
TEST(FaultPoints, AMistypedStopIsAnError) {
    TempDir dir;
    const std::string shown = "peabody render: error: PEABODY_TEST_STOP_AT=";
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"mid-write", "mid-write is not POINT:FRAME (a test hook: docs/rendering.md, \"Test hooks\")"},
        {"bogus:2",
         "bogus:2: unknown point 'bogus'; the points are before-frame, mid-write, before-rename and update-throws"},
        {"before-frame:x", "before-frame:x: 'x' is not a frame number"},
        {"mid-write:99", "mid-write:99: frame 99 is not among the frames rendered, so it would never stop"},
    };
    for (const auto& [value, message] : cases) {
        const RunResult r = run_peabody(shot_args(dir.path()), {}, {"PEABODY_TEST_STOP_AT=" + value});
        EXPECT_EQ(r.exit_code, 2) << value;
        EXPECT_EQ(r.err, shown + message + "\n");
        EXPECT_TRUE(files_in(dir.path()).empty()) << value << ": nothing is rendered";
    }
}

// A frame is a number however it is written: the check takes "03" for frame
// 3, and so must the points, or a value the check lets through would never
// stop (or throw) and its test would pass without testing anything.
TEST(FaultPoints, AFrameWithLeadingZerosIsThatFrame) {
    auto tiny = [](const fs::path& dir) {
        return std::vector<std::string>{"render", kShot, "-o", (dir / "f.####.png").string(), "--res", "48x27",
                                        "--spp", "1", "--frames", "0-4", "-q"};
    };
    // It throws at frame 2, written 02: that frame fails, the others render.
    TempDir thrown;
    const RunResult r = run_peabody(tiny(thrown.path()), {}, {"PEABODY_TEST_STOP_AT=update-throws:02"});
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_EQ(r.err,
              "peabody render: error: frame 2: a test fault at update-throws:2 (PEABODY_TEST_STOP_AT)\n"
              "peabody render: error: 1 frame failed: 2\n");
    EXPECT_EQ(names_of(files_in(thrown.path())),
              (std::set<std::string>{"f.0000.png", "f.0001.png", "f.0003.png", "f.0004.png"}));
    // It stops at frame 3, written 003, as the frame's file is being
    // written: the frames before it stand, its own does not yet.
    TempDir stopped;
    PeabodyProcess p(tiny(stopped.path()), {}, {"PEABODY_TEST_STOP_AT=mid-write:003"});
    const bool stop = p.wait_until_stopped(120);
    if (stop) {
        EXPECT_EQ(names_of(files_in(stopped.path())).count("f.0003.png"), 0u);
        for (int f = 0; f <= 2; ++f)
            EXPECT_EQ(names_of(files_in(stopped.path())).count(fmt::format("f.{:04d}.png", f)), 1u) << f;
        p.signal(SIGKILL);
        p.signal(SIGCONT);
    }
    const RunResult end = p.wait(120);
    EXPECT_TRUE(stop) << "never stopped at mid-write of frame 3; it ended with " << end.exit_code << ": " << end.err;
    if (stop) {
        EXPECT_EQ(end.exit_code, 128 + SIGKILL);
    }
}

TEST_P(KilledAt, ResumesByteIdentical) {
    const std::string point = GetParam();
    TempDir dir;
    const RunResult killed = interrupt_at(dir.path(), point, SIGKILL);
    EXPECT_EQ(killed.exit_code, 128 + SIGKILL);
    expect_only_whole_frames(dir.path());
    EXPECT_EQ(outputs_in(dir.path()), first_three_frames());
    const std::set<std::string> temporaries = temporaries_in(dir.path());
    if (point == "before-frame") {
        EXPECT_TRUE(temporaries.empty());
    } else {
        // The first output's (the EXR's) temporary: hidden, of this host and
        // of the killed process.
        ASSERT_EQ(temporaries.size(), 1u);
        EXPECT_TRUE(std::regex_match(*temporaries.begin(), std::regex(R"(\.f\.0003\.exr\..+\.\d+\.tmp)")))
            << *temporaries.begin();
        const auto size = fs::file_size(dir.path() / *temporaries.begin());
        if (point == "mid-write") EXPECT_LT(size, reference_->at("f.0003.exr").size()) << "only its header";
        else EXPECT_EQ(read_text((dir.path() / *temporaries.begin()).string()), reference_->at("f.0003.exr"));
    }
    const std::string foreign = ".f.0005.exr.another-host.12345.tmp";
    std::ofstream(dir.path() / foreign) << "another machine's frame in progress";

    const RunResult resumed = run_peabody(shot_args(dir.path(), {"--resume", "-t", "1"}));
    ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
    for (const std::string& t : temporaries) EXPECT_FALSE(fs::exists(dir.path() / t)) << t;
    ASSERT_TRUE(fs::exists(dir.path() / foreign));
    fs::remove(dir.path() / foreign);
    expect_identical_to_reference(dir.path());
}

// SIGTERM (a scheduler's preemption) at the same points: the render stops
// cleanly, exits 143, leaves no temporary and nothing but whole frames, and
// resumes to the same bytes. Before frame 3 it is not traced; once its
// outputs are being written they are finished (the frame was already traced).
class TerminatedAt : public Faults, public ::testing::WithParamInterface<const char*> {};

TEST_P(TerminatedAt, ResumesByteIdentical) {
    const std::string point = GetParam();
    TempDir dir;
    const RunResult terminated = interrupt_at(dir.path(), point, SIGTERM);
    EXPECT_EQ(terminated.exit_code, 128 + SIGTERM) << terminated.err;
    EXPECT_TRUE(temporaries_in(dir.path()).empty());
    expect_only_whole_frames(dir.path());
    std::set<std::string> expected = first_three_frames();
    if (point != "before-frame") expected.insert({"f.0003.exr", "f.0003.png"});
    EXPECT_EQ(outputs_in(dir.path()), expected);
    const RunResult resumed = run_peabody(shot_args(dir.path(), {"--resume"}));
    ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
    expect_identical_to_reference(dir.path());
}

// A hang-up (the terminal or the ssh session closing) stops the render as
// SIGTERM does: exit 129, whole frames only, and --resume finishes it.
TEST_F(Faults, AHangUpStopsCleanlyAndResumesByteIdentical) {
    TempDir dir;
    const RunResult hung_up = interrupt_at(dir.path(), "before-frame", SIGHUP);
    EXPECT_EQ(hung_up.exit_code, 128 + SIGHUP) << hung_up.err;
    EXPECT_TRUE(temporaries_in(dir.path()).empty());
    EXPECT_EQ(outputs_in(dir.path()), first_three_frames());
    const RunResult resumed = run_peabody(shot_args(dir.path(), {"--resume"}));
    ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
    expect_identical_to_reference(dir.path());
}

// Under nohup (SIGHUP ignored when peabody starts) a hang-up changes
// nothing: the render goes on to the end.
TEST_F(Faults, AnIgnoredHangUpStaysIgnored) {
    TempDir dir;
    struct sigaction ignore {}, before {};
    ignore.sa_handler = SIG_IGN;
    ASSERT_EQ(sigaction(SIGHUP, &ignore, &before), 0);  // inherited by the child across exec
    RunResult r;
    {
        PeabodyProcess p(shot_args(dir.path(), {"-t", "2"}), {}, {"PEABODY_TEST_STOP_AT=before-frame:3"});
        sigaction(SIGHUP, &before, nullptr);
        ASSERT_TRUE(p.wait_until_stopped(120)) << "never reached before-frame of frame 3";
        p.signal(SIGHUP);
        p.signal(SIGCONT);
        r = p.wait(120);
    }
    EXPECT_EQ(r.exit_code, 0) << r.err;
    expect_identical_to_reference(dir.path());
}

// "mid-write" -> "MidWrite": a test name gtest accepts.
std::string point_name(const ::testing::TestParamInfo<const char*>& point) {
    std::string name;
    bool upper = true;
    for (const char* c = point.param; *c; ++c) {
        if (*c == '-') upper = true;
        else name += upper ? static_cast<char>(std::toupper(static_cast<unsigned char>(*c))) : *c, upper = false;
    }
    return name;
}
INSTANTIATE_TEST_SUITE_P(Points, KilledAt, ::testing::Values("before-frame", "mid-write", "before-rename"), point_name);
INSTANTIATE_TEST_SUITE_P(Points, TerminatedAt, ::testing::Values("before-frame", "mid-write", "before-rename"), point_name);

// An exception while a frame is posed (what an Embree error in its update
// throws; the test hook throws one there) fails that frame only, as
// frame_loop.h promises: the frames before and after it are written, the
// error names the frame, the failed frame is listed, and the run exits 1.
TEST(FaultPoints, AThrowInOneFramesUpdateFailsThatFrameOnly) {
    // The demo shot, tiny, into DIR/f.####.png: --frames LIST or --frame N.
    auto tiny = [](const fs::path& dir, const std::string& which, const std::string& frames) {
        return std::vector<std::string>{"render", kShot, "-o",  (dir / "f.####.png").string(), "--res", "48x27",
                                        "--spp",  "1",   which, frames,                        "-q"};
    };
    const std::string throws = "PEABODY_TEST_STOP_AT=update-throws:2";
    const std::string error = "peabody render: error: frame 2: a test fault at update-throws:2 (PEABODY_TEST_STOP_AT)\n";
    TempDir dir;
    const RunResult r = run_peabody(tiny(dir.path(), "--frames", "0-4"), {}, {throws});
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_EQ(r.err, error + "peabody render: error: 1 frame failed: 2\n");
    EXPECT_EQ(names_of(files_in(dir.path())),
              (std::set<std::string>{"f.0000.png", "f.0001.png", "f.0003.png", "f.0004.png"}));

    // Alone, the frame fails the same way (exit 1: not the input's fault),
    // and the same frame renders when nothing throws.
    TempDir one;
    const RunResult single = run_peabody(tiny(one.path(), "--frame", "2"), {}, {throws});
    EXPECT_EQ(single.exit_code, 1) << single.err;
    EXPECT_EQ(single.err, error);
    EXPECT_TRUE(files_in(one.path()).empty());
    ASSERT_EQ(run_peabody(tiny(one.path(), "--frame", "2")).exit_code, 0);
    EXPECT_EQ(names_of(files_in(one.path())), (std::set<std::string>{"f.0002.png"}));
}

// The thread count changes how tiles are shared out, never a byte: one
// thread writes what the reference's two did.
TEST_F(Faults, OneThreadAndTwoThreadsWriteIdenticalFiles) {
    TempDir dir;
    const RunResult r = run_peabody(shot_args(dir.path(), {"-t", "1"}));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    expect_identical_to_reference(dir.path());
}

// Checks a run whose every write fails: an error naming each frame and its
// file, exit 1, the failed frames listed, nothing under an output name and
// no temporary left.
void expect_every_frame_failed(const RunResult& r, const fs::path& dir, const std::string& reason,
                               const std::string& extension = "exr") {
    EXPECT_EQ(r.exit_code, 1) << r.err;
    for (int frame : {0, 1, 2}) {
        const std::string line = "peabody render: error: frame " + std::to_string(frame) + ": cannot write '" +
                                 (dir / ("f.000" + std::to_string(frame) + "." + extension)).string() + "'";
        EXPECT_NE(r.err.find(line), std::string::npos) << line << "\n" << r.err;
    }
    EXPECT_NE(r.err.find(reason), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("3 frames failed: 0, 1, 2"), std::string::npos) << r.err;
    if (fs::exists(dir))
        for (const auto& e : fs::directory_iterator(dir)) ADD_FAILURE() << e.path() << " left behind";
}

std::vector<std::string> three_frames(const fs::path& dir, const std::string& extension) {
    return {"render", kShot, "-o", (dir / ("f.####." + extension)).string(), "--res", "240x135", "--spp", "1",
            "--frames", "0-2", "-q"};
}

std::vector<std::string> three_exr_frames(const fs::path& dir) { return three_frames(dir, "exr"); }

// The display formats' own libraries do not all report a failed write
// (libpng's writer left a short file and said nothing, libjpeg's ended the
// process), so each is encoded in memory and written by peabody: the same
// clean failure as for EXR. Each of these frames is 11 to 22 KiB.
TEST(DiskFull, FileSizeLimitFailsEachFrameOfADisplayFormatCleanly) {
    for (const std::string extension : {"png", "jpg", "gif"}) {
        TempDir dir;
        const fs::path out = dir.path() / "out";
        PeabodyProcess p(three_frames(out, extension), {}, {}, 4096);
        expect_every_frame_failed(p.wait(120), out, "File too large", extension);
    }
}

// A full disk, simulated where any user can: the file size limit makes every
// write past 4 KiB fail (EFBIG), as ENOSPC would.
TEST(DiskFull, FileSizeLimitFailsEachFrameCleanly) {
    TempDir dir;
    const fs::path out = dir.path() / "out";
    PeabodyProcess p(three_exr_frames(out), {}, {}, 4096);
    expect_every_frame_failed(p.wait(120), out, "File too large");
}

// A mount point of the test's own: a real full disk (tmpfs of 64 KiB, where
// one 240x135 EXR is about 180 KiB) and a read-only folder. Needs the
// right to mount (root in CI); skipped, with the reason, without it.
class MountedFolder : public ::testing::Test {
protected:
    void mount_tmpfs(bool read_only) {
        point_ = dir_.path() / "mnt";
        fs::create_directories(point_);
        if (::mount("tmpfs", point_.c_str(), "tmpfs", read_only ? MS_RDONLY : 0, "size=64k") != 0)
            GTEST_SKIP() << "cannot mount a tmpfs here (" << std::strerror(errno) << "): needs root";
        mounted_ = true;
    }
    void TearDown() override {
        if (mounted_) ::umount(point_.c_str());
    }
    TempDir dir_;
    fs::path point_;
    bool mounted_ = false;
};

TEST_F(MountedFolder, FullDiskFailsEachFrameCleanly) {
    mount_tmpfs(false);
    if (!mounted_) return;
    const RunResult r = run_peabody(three_exr_frames(point_), {}, {}, 120);
    expect_every_frame_failed(r, point_, "No space left on device");
}

// A PNG of these is 21 KiB: the disk is filled to within 4 KiB first.
TEST_F(MountedFolder, FullDiskFailsEachPngFrameCleanly) {
    mount_tmpfs(false);
    if (!mounted_) return;
    std::ofstream(point_ / "filler", std::ios::binary) << std::string(60 * 1024, 'x');
    const RunResult r = run_peabody(three_frames(point_, "png"), {}, {}, 120);
    fs::remove(point_ / "filler");
    expect_every_frame_failed(r, point_, "No space left on device", "png");
}

TEST_F(MountedFolder, ReadOnlyFolderFailsEachFrameCleanly) {
    mount_tmpfs(true);
    if (!mounted_) return;
    const RunResult r = run_peabody(three_exr_frames(point_), {}, {}, 120);
    expect_every_frame_failed(r, point_, "Read-only file system");
}

}  // namespace
