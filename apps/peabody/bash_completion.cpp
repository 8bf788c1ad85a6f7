#include "bash_completion.h"

#include <fmt/format.h>

#include <map>
#include <vector>

#include "cli_common.h"
#include "limit_options.h"

namespace peabody::cli {

namespace {

// What completion needs of one command, keyed by its path: "peabody",
// "peabody render", "peabody golden record" (bash's associative arrays take
// no empty key).
struct CommandWords {
    std::vector<std::string> subcommands;
    std::vector<std::string> flags;         // every name: -o --output --resume ...
    std::vector<std::string> with_value;    // the names that take a value
    std::map<std::string, std::string> choices;  // option name -> its allowed values
    std::map<std::string, std::string> lists;    // option name -> the names its comma-separated list takes
    std::map<std::string, std::string> names;    // option name -> its NAME= words (--limit spp=...)
    std::vector<std::string> folders;       // options whose value is a folder
    std::vector<std::string> numbers;       // options whose value is a number: nothing to offer
    std::string positional = "files";       // what a bare word is: "scenes", "psurfs", "files", "choices" or "none"
    std::string positional_choices;         // for "choices": the values a bare word may take
};

std::string join(const std::vector<std::string>& words) {
    std::string s;
    for (const std::string& w : words) s += (s.empty() ? "" : " ") + w;
    return s;
}

// CLI11's type name is "TYPE" or "TYPE:VALIDATOR:...", with a set of
// choices written "{a,b,c}" (one_of), and a comma-separated list of them
// "{a,b,c}[,...]" (list_of).
bool is_list_type(const std::string& type_name) { return type_name.find("}[,...]") != std::string::npos; }

std::string choices_of(const std::string& type_name) {
    size_t open = type_name.find('{'), close = type_name.find('}');
    if (open == std::string::npos || close == std::string::npos || close < open) return "";
    std::string set = type_name.substr(open + 1, close - open - 1);
    for (char& c : set)
        if (c == ',') c = ' ';
    return set;
}

bool is_number_type(const std::string& type_name) {
    std::string base = type_name.substr(0, type_name.find(':'));
    return base == "INT" || base == "UINT" || base == "FLOAT" || base == "NUMBER";
}

void collect(CLI::App& cmd, const std::string& path, std::map<std::string, CommandWords>& into) {
    CommandWords& words = into[path];
    // Option groups are nameless subcommands: their options are the command's (options_of).
    for (CLI::App* sub : cmd.get_subcommands([](CLI::App* s) { return !s->get_name().empty(); })) {
        words.subcommands.push_back(sub->get_name());
        collect(*sub, path + " " + sub->get_name(), into);
    }
    bool scene_positional = false;
    for (const CLI::Option* opt : options_of(cmd)) {
        const std::string type = opt->get_type_name();
        if (opt->get_positional() && opt->nonpositional() == false) {
            const std::string& name = opt->get_name();
            if (name == "scene") scene_positional = true;
            else if (std::string c = choices_of(type); !c.empty()) words.positional = "choices", words.positional_choices = c;
            else if (name == "input" && path == "peabody bps") words.positional = "psurfs";
            continue;
        }
        std::vector<std::string> names;
        for (const std::string& s : opt->get_snames()) names.push_back("-" + s);
        for (const std::string& l : opt->get_lnames()) names.push_back("--" + l);
        for (const std::string& n : names) {
            words.flags.push_back(n);
            if (opt->get_type_size() == 0) continue;  // a flag
            words.with_value.push_back(n);
            if (std::string c = choices_of(type); !c.empty()) (is_list_type(type) ? words.lists : words.choices)[n] = c;
            else if (n == "--limit") words.names[n] = join(limit_names());
            else if (n == "-I" || n == "--include-dir" || n == "--dir" || n == "--report") words.folders.push_back(n);
            else if (is_number_type(type)) words.numbers.push_back(n);
        }
    }
    if (scene_positional) words.positional = "scenes";
    if (!words.subcommands.empty()) words.positional = "none";
}

// A bash associative array literal: [key]="value" ...
std::string assoc(const std::map<std::string, std::string>& entries) {
    std::string s;
    for (const auto& [k, v] : entries) s += fmt::format("\n        [\"{}\"]=\" {} \"", k, v);
    return s;
}

}  // namespace

std::string bash_completion_script(CLI::App& app) {
    std::map<std::string, CommandWords> commands;
    collect(app, "peabody", commands);
    std::map<std::string, std::string> subs, flags, takes, folders, numbers, kinds, choices, lists, names, words_of;
    for (const auto& [path, w] : commands) {
        subs[path] = join(w.subcommands);
        flags[path] = join(w.flags);
        takes[path] = join(w.with_value);
        folders[path] = join(w.folders);
        numbers[path] = join(w.numbers);
        kinds[path] = w.positional;
        if (!w.positional_choices.empty()) words_of[path] = w.positional_choices;
        for (const auto& [opt, values] : w.choices) choices[path + " " + opt] = values;
        for (const auto& [opt, values] : w.lists) lists[path + " " + opt] = values;
        for (const auto& [opt, values] : w.names) names[path + " " + opt] = values;
    }
    // Keys and values are padded with spaces so that a word is found with
    // " $word " inside them.
    return fmt::format(R"(# bash completion for peabody, generated by `peabody completion bash`.
# Subcommands, their flags, the values of flags with a fixed set of choices
# (each item of a comma-separated list of them), the names of --limit,
# folders for folder options, and peabody's file kinds where a scene or a
# psurf is expected.
_peabody()
{{
    local cur=${{COMP_WORDS[COMP_CWORD]}} prev=${{COMP_WORDS[COMP_CWORD-1]}}
    local -A subs=({})
    local -A flags=({})
    local -A takes=({})
    local -A folders=({})
    local -A numbers=({})
    local -A kinds=({})
    local -A choices=({})
    local -A lists=({})
    local -A names=({})
    local -A words=({})
    local path=peabody word i skip=0
    for ((i = 1; i < COMP_CWORD; i++)); do
        word=${{COMP_WORDS[i]}}
        if ((skip)); then skip=0; continue; fi
        if [[ $word == -* ]]; then
            [[ $word != *=* && ${{takes[$path]}} == *" $word "* ]] && skip=1
        elif [[ ${{subs[$path]}} == *" $word "* ]]; then
            path="$path $word"
        fi
    done
    COMPREPLY=()
    if [[ $cur != -* && ${{takes[$path]}} == *" $prev "* ]]; then
        if [[ -n ${{choices["$path $prev"]}} ]]; then
            COMPREPLY=($(compgen -W "${{choices["$path $prev"]}}" -- "$cur"))
        elif [[ -n ${{lists["$path $prev"]}} ]]; then
            # The item after the last comma; the ones before it stay.
            local done=
            [[ $cur == *,* ]] && done=${{cur%,*}},
            compopt -o nospace 2>/dev/null
            COMPREPLY=($(compgen -P "$done" -W "${{lists["$path $prev"]}}" -- "${{cur##*,}}"))
        elif [[ -n ${{names["$path $prev"]}} ]]; then
            compopt -o nospace 2>/dev/null
            COMPREPLY=($(compgen -S = -W "${{names["$path $prev"]}}" -- "$cur"))
        elif [[ ${{folders[$path]}} == *" $prev "* ]]; then
            compopt -o filenames 2>/dev/null
            COMPREPLY=($(compgen -d -- "$cur"))
        elif [[ ${{numbers[$path]}} != *" $prev "* ]]; then
            compopt -o filenames 2>/dev/null
            COMPREPLY=($(compgen -f -- "$cur"))
        fi
        return 0
    fi
    if [[ $cur == -* ]]; then
        COMPREPLY=($(compgen -W "${{flags[$path]}}" -- "$cur"))
        return 0
    fi
    case ${{kinds[$path]# }} in
        "none "*) COMPREPLY=($(compgen -W "${{subs[$path]}}" -- "$cur")) ;;
        "choices "*) COMPREPLY=($(compgen -W "${{words[$path]}}" -- "$cur")) ;;
        "scenes "*)
            compopt -o filenames 2>/dev/null
            COMPREPLY=($(compgen -d -- "$cur") $(compgen -f -X '!*.env' -- "$cur") $(compgen -f -X '!*.fig' -- "$cur")
                $(compgen -f -X '!*.post' -- "$cur") $(compgen -f -X '!*.mgp' -- "$cur")) ;;
        "psurfs "*)
            compopt -o filenames 2>/dev/null
            COMPREPLY=($(compgen -d -- "$cur") $(compgen -f -X '!*.pss' -- "$cur")) ;;
        *)
            compopt -o filenames 2>/dev/null
            COMPREPLY=($(compgen -f -- "$cur")) ;;
    esac
    return 0
}}
complete -F _peabody peabody
)",
                       assoc(subs), assoc(flags), assoc(takes), assoc(folders), assoc(numbers), assoc(kinds),
                       assoc(choices), assoc(lists), assoc(names), assoc(words_of));
}

}  // namespace peabody::cli
