// --frames lists (docs/motion.md): what each form means, and where errors point.
#include <gtest/gtest.h>

#include "motion/frame_list.h"

using namespace peabody;

namespace {
std::vector<int> frames(std::string_view text) {
    FrameList l = parse_frame_list(text);
    EXPECT_TRUE(l.ok()) << text << ": " << l.error;
    return l.frames;
}
}  // namespace

TEST(FrameList, Forms) {
    EXPECT_EQ(frames("7"), (std::vector<int>{7}));
    EXPECT_EQ(frames("1-5"), (std::vector<int>{1, 2, 3, 4, 5}));
    EXPECT_EQ(frames("1-10:4"), (std::vector<int>{1, 5, 9}));
    EXPECT_EQ(frames("1,5,9"), (std::vector<int>{1, 5, 9}));
    EXPECT_EQ(frames("0-2,10,20-30:5"), (std::vector<int>{0, 1, 2, 10, 20, 25, 30}));
    EXPECT_EQ(frames("5-5"), (std::vector<int>{5}));
    EXPECT_EQ(frames("7:3"), (std::vector<int>{7}));  // a step over one frame
}

TEST(FrameList, OrderAsWrittenEachFrameOnce) {
    EXPECT_EQ(frames("9,1-3,2,9"), (std::vector<int>{9, 1, 2, 3}));
}

TEST(FrameList, ErrorsPointAtTheProblem) {
    struct Case {
        const char* text;
        size_t offset;
        const char* message;
    };
    const Case cases[] = {
        {"", 0, "expected frames such as 1-120, 1-120:10 or 1,5,9"},
        {"x", 0, "expected a frame number"},
        {"1-", 2, "expected the last frame of the range"},
        {"10-5", 3, "the range ends at 5 before it starts at 10"},
        {"1-10:0", 5, "the step of a range must be at least 1"},
        {"1,,2", 2, "expected a frame number"},
        {"1;2", 1, "expected ',', '-' or ':' after a frame number, found ';'"},
        {"1-3:2:2", 5, "expected ',' after the step, found ':'"},
        {"1-3-5", 3, "expected ',' or ':' after the range, found '-'"},
        {"1,", 2, "expected a frame number"},
        {"99999999999", 0, "frame numbers go up to 2147483647"},
        {"0-20000000", 0, "more than 10000000 frames (the limit frames); split the sequence"},
    };
    for (const Case& c : cases) {
        const FrameList l = parse_frame_list(c.text);
        EXPECT_FALSE(l.ok()) << c.text;
        EXPECT_EQ(l.error, c.message) << c.text;
        EXPECT_EQ(l.error_offset, c.offset) << c.text;
    }
}

// The span of the motions in whole frames at a frame rate: frame f is at f / fps.
TEST(FramesSpanning, WholeFramesCoveringTheMotions) {
    FrameList shot = frames_spanning(0, 4, 24);
    ASSERT_TRUE(shot.ok());
    EXPECT_EQ(shot.frames.size(), 97u);
    EXPECT_EQ(shot.frames.front(), 0);
    EXPECT_EQ(shot.frames.back(), 96);
    // 2.5 s at 24 fps is frame 60 exactly, not 61, despite rounding.
    EXPECT_EQ(frames_spanning(0, 2.5, 24).frames.back(), 60);
    EXPECT_EQ(frames_spanning(0.5, 1.01, 10).frames, (std::vector<int>{5, 6, 7, 8, 9, 10, 11}));
    EXPECT_EQ(frames_spanning(-2, 0.1, 10).frames, (std::vector<int>{0, 1}));  // never before frame 0
    EXPECT_EQ(frames_spanning(3, 3, 24).frames, (std::vector<int>{72}));
    FrameList before = frames_spanning(-3, -1, 24);
    EXPECT_FALSE(before.ok());
    EXPECT_NE(before.error.find("before frame 0"), std::string::npos);
    EXPECT_FALSE(frames_spanning(0, 1e9, 24).ok());
}
