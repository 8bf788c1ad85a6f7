#include "parse_errors.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <string_view>
#include <vector>

#include "cli_common.h"
#include "core/suggest.h"

namespace peabody::cli {

namespace {

// The deepest command parsed, and its name as the user typed it: "peabody
// golden record".
struct Command {
    const CLI::App* app;
    std::string name;
};

Command parsed_command(const CLI::App& top) {
    Command c{&top, "peabody"};
    for (;;) {
        const std::vector<CLI::App*> parsed = c.app->get_subcommands();
        auto named =
            std::find_if(parsed.begin(), parsed.end(), [](const CLI::App* s) { return !s->get_name().empty(); });
        if (named == parsed.end()) return c;
        c.app = *named;
        c.name += " " + c.app->get_name();
    }
}

// An argument left over that was meant as an option: "--sp", "--sp=4", "-x";
// not "-" (standard input) nor a negative number.
bool is_option_word(const std::string& word) {
    return word.size() > 1 && word[0] == '-' && !std::isdigit(static_cast<unsigned char>(word[1])) && word[1] != '.';
}

std::string quoted_list(const std::vector<std::string>& words) {
    std::string s;
    for (const std::string& w : words) s += fmt::format("{}'{}'", s.empty() ? "" : ", ", w);
    return s;
}

// "unknown option '--sp'; did you mean '--spp'?": the closest of the
// command's option names, compared without their dashes so that "-spp"
// finds "--spp" and "-x" is not taken for "-q".
std::string unknown_option(const Command& command, const std::string& word) {
    const std::string name = word.substr(0, word.find('='));
    const std::string bare = name.substr(name.find_first_not_of('-'));
    std::vector<std::string> names;
    for (const CLI::Option* opt : options_of(*command.app)) {
        for (const std::string& s : opt->get_snames()) names.push_back("-" + s);
        for (const std::string& l : opt->get_lnames()) names.push_back("--" + l);
    }
    std::vector<std::string_view> bares;
    std::string_view near;
    for (const std::string& n : names) {
        bares.push_back(std::string_view(n).substr(n.find_first_not_of('-')));
        if (bares.back() == bare) near = n;
    }
    if (near.empty()) {
        const std::string_view b = closest(bare, bares);
        for (size_t i = 0; i < names.size() && !b.empty(); ++i)
            if (bares[i] == b) near = names[i];
    }
    if (near.empty()) return fmt::format("unknown option '{}' ({} --help lists them)", name, command.name);
    return fmt::format("unknown option '{}'; did you mean '{}'?", name, near);
}

std::string unknown_command(const Command& command, const std::string& word) {
    std::vector<std::string> names;
    for (const CLI::App* sub : command.app->get_subcommands([](const CLI::App* s) { return !s->get_name().empty(); }))
        names.push_back(sub->get_name());
    const std::string_view near = closest(word, std::vector<std::string_view>(names.begin(), names.end()));
    if (!near.empty()) return fmt::format("unknown command '{}'; did you mean '{}'?", word, near);
    std::string list;
    for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
    return fmt::format("unknown command '{}'; the commands are {} ({} --help says what each does)", word, list,
                       command.name);
}

// The first option group of `cmd` given fewer options than it requires (or
// more than it allows), as "give DESCRIPTION: --a or --b"; "" when none is.
std::string unmet_option_group(const CLI::App& cmd) {
    for (const CLI::App* group : cmd.get_subcommands([](const CLI::App* s) { return s->get_name().empty(); })) {
        std::vector<std::string> names;
        size_t used = 0;
        for (const CLI::Option* opt : options_of(*group)) {
            if (opt == group->get_help_ptr()) continue;
            names.push_back(opt->get_name(false, true));
            used += opt->count() > 0 ? 1 : 0;
        }
        const size_t min = group->get_require_option_min(), max = group->get_require_option_max();
        if (used >= min && (max == 0 || used <= max)) continue;
        std::string what = group->get_description();
        if (!what.empty()) what[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(what[0])));
        const std::string options = or_list(names);
        if (used < min)
            return min == 1 ? fmt::format("give {}: {}", what, options)
                            : fmt::format("give {} of {}: {}", min, what, options);
        return fmt::format("give at most {} of {}: {}", max, what, options);
    }
    return {};
}

std::string lines(const std::string& command, const std::vector<std::string>& messages) {
    std::string out;
    for (const std::string& m : messages) out += fmt::format("{}: error: {}\n", command, m);
    return out;
}

}  // namespace

std::string parse_error_message(const CLI::App& top, const CLI::Error& error, const std::string& hint) {
    const Command command = parsed_command(top);
    const std::vector<std::string> left = top.remaining(true);
    const bool required = dynamic_cast<const CLI::RequiredError*>(&error) != nullptr;
    const bool extras = dynamic_cast<const CLI::ExtrasError*>(&error) != nullptr;
    if (required || extras) {
        const bool wants_command =
            required && command.app->get_require_subcommand_min() > 0 &&
            !command.app->get_subcommands([](const CLI::App* s) { return !s->get_name().empty(); }).empty();
        // `golden recrd --dir g`: the options are the unknown command's.
        if (wants_command && !left.empty() && !is_option_word(left.front()))
            return lines(command.name, {unknown_command(command, left.front())});
        // An unknown option explains more than what it left missing.
        std::vector<std::string> unknown;
        for (const std::string& word : left)
            if (is_option_word(word)) unknown.push_back(unknown_option(command, word));
        if (!unknown.empty()) return lines(command.name, unknown);
        if (wants_command) {
            const std::string usage = command.app == &top ? top.help() : command.app->help(top.get_name());
            return usage + lines(command.name, {"no command given"});
        }
        if (extras)
            return lines(command.name, {fmt::format("unexpected argument{} {}{}", left.size() == 1 ? "" : "s",
                                                    quoted_list(left), hint)});
        if (std::string group = unmet_option_group(*command.app); !group.empty())
            return lines(command.name, {group});
    }
    std::string message = error.what();
    if (!message.empty()) message[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(message[0])));
    return lines(command.name, {message + (required ? hint : std::string())});
}

}  // namespace peabody::cli
