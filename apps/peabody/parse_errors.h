// How a command line that CLI11 refused is told: like every other
// diagnostic of peabody, "peabody render: error: MESSAGE", naming the
// deepest command parsed, in peabody's words rather than CLI11's sentences.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

namespace peabody::cli {

// The text to print for `error`, raised parsing the command line of `top`:
//  - a word where a command was expected: "unknown command 'chek'; did you
//    mean 'check'?" (or the commands listed when none is close);
//  - no command at all: the usage, then "no command given";
//  - an option the command does not have, one line each: "unknown option
//    '--sp'; did you mean '--spp'?" (told before an option missing, which
//    it may be the misspelling of);
//  - arguments left over: "unexpected arguments 'b.env', 'c.env'";
//  - too few options of a group: "give the moment to capture: --time or
//    -f,--frame" (the group's description);
//  - anything else: CLI11's message, its first letter in lower case.
// `hint` follows the message of an option missing or an argument left over.
std::string parse_error_message(const CLI::App& top, const CLI::Error& error, const std::string& hint = {});

}  // namespace peabody::cli
