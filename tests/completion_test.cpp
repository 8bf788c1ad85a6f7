// The bash completion script of `peabody completion bash`, run by bash as a
// user's TAB runs it: what it offers after a flag and for a word.
#include <gtest/gtest.h>

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "support/test_support.h"

using peabody::test::run_peabody;
using peabody::test::TempDir;

namespace {

// What _peabody offers for the command line `words`, the last being the word
// under the cursor, one entry per offer, in bash's order.
std::vector<std::string> complete(const std::vector<std::string>& words) {
    static TempDir dir;
    static const std::string script = [] {
        const auto r = run_peabody({"completion", "bash"});
        EXPECT_EQ(r.exit_code, 0) << r.err;
        dir.write("figs/arm.env", "");  // a folder, which a scene may be in
        return dir.write("peabody.bash", r.out);
    }();
    std::string array;
    for (const std::string& w : words) array += " '" + w + "'";
    const std::string driver = dir.write(
        "driver.bash", "source '" + script + "'\nCOMP_WORDS=(peabody" + array + ")\nCOMP_CWORD=" +
                           std::to_string(words.size()) + "\n_peabody 2>/dev/null\nprintf '%s\\n' \"${COMPREPLY[@]}\"\n");
    // Run in the folder of the script, so that only its files are offered.
    FILE* pipe = popen(("cd '" + dir.path().string() + "' && bash --norc --noprofile '" + driver + "'").c_str(), "r");
    EXPECT_NE(pipe, nullptr);
    std::string out;
    char buf[4096];
    for (size_t n; pipe && (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) out.append(buf, n);
    if (pipe) {
        EXPECT_EQ(pclose(pipe), 0) << out;
    }
    std::vector<std::string> offers;
    std::istringstream in(out);
    for (std::string line; std::getline(in, line);)
        if (!line.empty()) offers.push_back(line);
    return offers;
}

using Offers = std::vector<std::string>;

}  // namespace

TEST(Completion, ChoiceFlagsOfferTheirValues) {
    EXPECT_EQ(complete({"render", "x.env", "--progress", ""}), (Offers{"auto", "bar", "json", "none"}));
    EXPECT_EQ(complete({"render", "x.env", "--compression", ""}),
              (Offers{"none", "rle", "zips", "zip", "piz", "pxr24", "b44", "b44a", "dwaa", "dwab"}));
    EXPECT_EQ(complete({"render", "--compression", "dw"}), (Offers{"dwaa", "dwab"}));
}

// --aov takes a comma-separated list: each name is completed after the last comma.
TEST(Completion, AovListOffersLayerNames) {
    EXPECT_EQ(complete({"render", "x.env", "--aov", ""}),
              (Offers{"all", "none", "Z", "N", "albedo", "ids", "ambient", "unlit", "lights"}));
    EXPECT_EQ(complete({"render", "x.env", "--aov", "Z,a"}), (Offers{"Z,all", "Z,albedo", "Z,ambient"}));
    EXPECT_EQ(complete({"render", "x.env", "--aov", "Z,N,un"}), (Offers{"Z,N,unlit"}));
}

// --limit NAME=VALUE: the names of the limits, each with its '='.
TEST(Completion, LimitOffersLimitNames) {
    EXPECT_EQ(complete({"check", "x.env", "--limit", "sp"}), (Offers{"spp="}));
    EXPECT_EQ(complete({"render", "--limit", "psurf-"}),
              (Offers{"psurf-nodes=", "psurf-faces=", "psurf-face-vertices="}));
    EXPECT_EQ(complete({"bps", "--limit", ""}).size(), 13u);
}

// Subcommands and flags, as before.
TEST(Completion, CommandsAndFlags) {
    EXPECT_EQ(complete({"ch"}), (Offers{"check"}));
    EXPECT_EQ(complete({"golden", "re"}), (Offers{"record"}));
    EXPECT_EQ(complete({"render", "--sp"}), (Offers{"--spp"}));
}

// Options in an option group (posture's --time and --frame) are the
// command's, and the group is no command: a bare word is a scene.
TEST(Completion, OptionGroupsBelongToTheirCommand) {
    EXPECT_EQ(complete({"posture", "x.env", "--ti"}), (Offers{"--time"}));
    EXPECT_EQ(complete({"posture", "--figure", "arm", "--time", "1", "fi"}), (Offers{"figs"}));
    EXPECT_EQ(complete({"posture", "--fr"}), (Offers{"--frame"}));
}
