#include "core/diagnostics.h"

#include <algorithm>

#include <fmt/format.h>

namespace peabody {

void DiagnosticSink::add(Diagnostic d) {
    if (d.severity == Severity::Error)
        ++errors_;
    else
        ++warnings_;
    if (diagnostics_.size() >= kMaxStored) {
        ++dropped_;
        return;
    }
    diagnostics_.push_back(std::move(d));
}

std::string format_location(SourceLoc loc, const SourceManager& sources) {
    LineCol lc = sources.line_col(loc);
    return fmt::format("{}:{}:{}", sources.file_of(loc).path, lc.line, lc.col);
}

static const char* inclusion_phrase(InclusionKind kind) {
    switch (kind) {
        case InclusionKind::Include: return "in file included from";
        case InclusionKind::FigureFile: return "in figure file instantiated from";
        case InclusionKind::PostureFile: return "in posture file instantiated from";
        case InclusionKind::MotionGroupFile: return "in motion group file instantiated from";
        case InclusionKind::Psurf: return "in psurf named from";
        case InclusionKind::Root: break;
    }
    return "from";
}

// Control bytes (a NUL in a broken file) would cut or garble a terminal's
// output; each becomes one '?' so the caret still lines up.
static std::string printable(std::string_view s) {
    std::string out(s);
    for (char& c : out) {
        unsigned char u = static_cast<unsigned char>(c);
        if ((u < 0x20 && c != '\t') || u == 0x7f) c = '?';
    }
    return out;
}

std::string format_diagnostic(const Diagnostic& d, const SourceManager& sources) {
    const char* severity = d.severity == Severity::Error ? "error" : "warning";
    std::string out;
    // The chain of reads that led to `loc`, nearest first, as compilers print it.
    auto chain = [&](SourceLoc loc) {
        for (uint32_t inc = loc.inclusion; sources.inclusion(inc).from.valid();
             inc = sources.inclusion(inc).from.inclusion) {
            const Inclusion& link = sources.inclusion(inc);
            out += fmt::format("{} {}:\n", inclusion_phrase(link.kind), format_location(link.from, sources));
        }
    };
    if (!d.loc.valid()) {
        if (d.named_at.valid()) {
            out += fmt::format("{} {}:\n", inclusion_phrase(d.named_as), format_location(d.named_at, sources));
            chain(d.named_at);
        }
        if (d.path.empty()) return out + fmt::format("peabody: {}: {}\n", severity, printable(d.message));
        return out + fmt::format("{}: {}: {}\n", d.path, severity, printable(d.message));
    }
    chain(d.loc);
    out += fmt::format("{}: {}: {}\n", format_location(d.loc, sources), severity, printable(d.message));
    std::string line = printable(sources.line_text(d.loc));
    size_t col0 = sources.line_col(d.loc).col - 1;  // 0-based byte in the line
    // A generated file may put megabytes on one line: show a window around
    // the column, with "..." where the line goes on.
    constexpr size_t kShown = 160;
    if (line.size() > kShown) {
        size_t first = col0 > kShown / 2 ? std::min(col0 - kShown / 2, line.size() - kShown) : 0;
        std::string window = line.substr(first, kShown);
        const bool cut_left = first > 0, cut_right = first + kShown < line.size();
        line = (cut_left ? "..." : "") + window + (cut_right ? "..." : "");
        col0 = col0 - first + (cut_left ? 3 : 0);
    }
    out += fmt::format("{}\n", line);
    std::string caret;
    for (size_t i = 0; i < col0 && i < line.size(); ++i) caret += line[i] == '\t' ? '\t' : ' ';
    caret += '^';
    out += caret + "\n";
    return out;
}

// Where a diagnostic stands in reading order: the offsets of each include
// (or figure file, psurf, ...) statement from the root file down, then its
// own. Loading reports in several passes; printing follows the text.
static std::vector<uint32_t> reading_order(const Diagnostic& d, const SourceManager& sources) {
    std::vector<uint32_t> key;
    if (!d.loc.valid()) return key;
    key.push_back(d.loc.offset);
    for (SourceLoc from = sources.inclusion(d.loc.inclusion).from; from.valid();
         from = sources.inclusion(from.inclusion).from)
        key.push_back(from.offset);
    std::reverse(key.begin(), key.end());
    return key;
}

std::string format_diagnostics(const DiagnosticSink& sink, const SourceManager& sources) {
    std::vector<std::pair<std::vector<uint32_t>, const Diagnostic*>> ordered;
    for (const Diagnostic& d : sink.diagnostics()) ordered.emplace_back(reading_order(d, sources), &d);
    std::stable_sort(ordered.begin(), ordered.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::string out;
    for (const auto& [key, d] : ordered) out += format_diagnostic(*d, sources);
    if (sink.dropped_count() > 0)
        out += fmt::format("peabody: note: {} further diagnostics not shown\n", sink.dropped_count());
    return out;
}

}  // namespace peabody
