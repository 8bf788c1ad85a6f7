// Diagnostics as values.
//
// Library code never prints or exits: it reports into a DiagnosticSink, and the
// command line decides how to show them and which exit status they mean. A
// diagnostic either has a position in a file read through the SourceManager, or
// names only a path (a file that could not be opened has no line to point at).
#pragma once

#include <string>
#include <vector>

#include "core/source.h"

namespace peabody {

enum class Severity { Warning, Error };

struct Diagnostic {
    Severity severity = Severity::Error;
    SourceLoc loc;     // valid when the problem has a position
    std::string path;  // used when loc is invalid (may be empty)
    std::string message;
    // For a diagnostic without a position (a binary psurf has no lines): where
    // the file was named, printed first as "in psurf named from a.env:3:17:".
    SourceLoc named_at;
    InclusionKind named_as = InclusionKind::Psurf;
};

class DiagnosticSink {
public:
    // Past this many stored diagnostics, further ones are only counted, so a
    // broken million-face psurf cannot exhaust memory with messages.
    static constexpr size_t kMaxStored = 1000;

    void error(SourceLoc loc, std::string message) { add(make(Severity::Error, loc, {}, std::move(message))); }
    void warning(SourceLoc loc, std::string message) { add(make(Severity::Warning, loc, {}, std::move(message))); }
    void file_error(std::string path, std::string message) {
        add(make(Severity::Error, {}, std::move(path), std::move(message)));
    }
    static Diagnostic make(Severity severity, SourceLoc loc, std::string path, std::string message) {
        Diagnostic d;
        d.severity = severity;
        d.loc = loc;
        d.path = std::move(path);
        d.message = std::move(message);
        return d;
    }
    void add(Diagnostic d);

    const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }
    size_t error_count() const { return errors_; }
    size_t warning_count() const { return warnings_; }
    size_t dropped_count() const { return dropped_; }
    bool has_errors() const { return errors_ > 0; }

private:
    std::vector<Diagnostic> diagnostics_;
    size_t errors_ = 0;
    size_t warnings_ = 0;
    size_t dropped_ = 0;
};

// Formats one diagnostic like a compiler: the include chain ("in file included
// from a.env:3:1:"), then "path:line:col: error: message", the source line and
// a caret under the column.
std::string format_diagnostic(const Diagnostic& d, const SourceManager& sources);

// "path:line:col" of a location.
std::string format_location(SourceLoc loc, const SourceManager& sources);

// All diagnostics in the order of the text they point at (files by where
// they were included), then a count of dropped ones if any.
std::string format_diagnostics(const DiagnosticSink& sink, const SourceManager& sources);

}  // namespace peabody
