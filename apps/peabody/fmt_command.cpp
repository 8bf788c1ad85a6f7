#include "fmt_command.h"

#include <sys/stat.h>

#include <cstdio>
#include <filesystem>
#include <variant>

#include <fmt/format.h>

#include "core/file_io.h"
#include "core/parser.h"
#include "core/printer.h"
#include "core/psurf_file.h"

namespace peabody::cli {

CLI::App* add_fmt_command(CLI::App& app, FmtOptions& o) {
    CLI::App* cmd = app.add_subcommand("fmt", "Print a peabody file (.env .fig .post .mgp) in canonical form");
    cmd->add_option("file", o.file, "The file; only it is read, not the files it names")->required();
    CLI::Option* out = last_wins(cmd->add_option("-o,--output", o.output,
                                                 "Write the canonical form to this file instead of standard output "
                                                 "(atomically)"));
    CLI::Option* in_place = cmd->add_flag("--in-place", o.in_place, "Rewrite FILE in canonical form (atomically)");
    cmd->add_flag("--check", o.check, "Write nothing; exit 1 naming FILE when it is not already in canonical form")
        ->excludes(out)
        ->excludes(in_place);
    in_place->excludes(out);
    add_limit_option(cmd, o.limit_overrides);
    return cmd;
}

int run_fmt(const FmtOptions& o) {
    const InputLimits limits = resolve_limits(o.limit_overrides).input();
    SourceManager sources;
    DiagnosticSink sink;
    // A psurf is polygon data in another syntax: read as the language it
    // gives an error for every comment and face.
    if (is_psurf_file_name(o.file)) {
        sink.file_error(o.file, fmt::format("'{}' is a psurf (polygon) file, not peabody language: fmt formats .env, "
                                            ".fig, .post and .mgp files (peabody check {} checks a psurf)",
                                            o.file, o.file));
        print_diagnostics(sink, sources);
        return kExitBadInput;
    }
    auto read = read_file(o.file, limits.file_bytes);
    if (auto* err = std::get_if<FileReadError>(&read)) {
        sink.file_error(o.file, fmt::format("cannot read '{}': {}", o.file, err->message));
        print_diagnostics(sink, sources);
        return kExitBadInput;
    }
    const uint32_t file = sources.add_file(o.file, std::move(std::get<std::string>(read)));
    const uint32_t inclusion = sources.add_inclusion(file, InclusionKind::Root, SourceLoc{});
    const std::string& original = sources.file(file).text;
    ParsedFile parsed = parse_file(original, inclusion, sink, limits);
    print_diagnostics(sink, sources);
    // A file that does not parse has no tree to print: nothing is written.
    if (sink.has_errors()) return kExitBadInput;
    const std::string text = print_file(parsed);

    if (o.check) {
        if (text == original) return kExitOk;
        std::fprintf(stderr, "%s: not in canonical form (peabody fmt --in-place %s rewrites it)\n", o.file.c_str(),
                     o.file.c_str());
        return kExitFailure;
    }
    if (o.in_place) {
        // Already canonical: leave the file (and its modification time) alone.
        if (text == original) return kExitOk;
        // Through a symbolic link, rewrite the file it points to, keeping
        // the link and the file's permissions.
        std::error_code ec;
        std::filesystem::path target = std::filesystem::canonical(o.file, ec);
        if (ec) target = o.file;
        struct stat st {};
        const bool had_mode = ::stat(target.c_str(), &st) == 0;
        try {
            write_output_file(target.string(), text);
        } catch (const Error& e) {
            return report_error("peabody fmt", e);
        }
        if (had_mode) ::chmod(target.c_str(), st.st_mode & 07777);
        return kExitOk;
    }
    if (!o.output.empty()) {
        try {
            write_output_file(o.output, text);
        } catch (const Error& e) {
            return report_error("peabody fmt", e);
        }
        return kExitOk;
    }
    std::fwrite(text.data(), 1, text.size(), stdout);
    return std::fflush(stdout) == 0 ? kExitOk : kExitFailure;
}

}  // namespace peabody::cli
