#include "core/source.h"

#include <algorithm>

namespace peabody {

uint32_t SourceManager::add_file(std::string path, std::string text) {
    if (auto existing = find_file(path)) return *existing;
    SourceFile f;
    f.path = std::move(path);
    f.text = std::move(text);
    files_.push_back(std::move(f));
    return static_cast<uint32_t>(files_.size() - 1);
}

std::optional<uint32_t> SourceManager::find_file(std::string_view path) const {
    for (uint32_t i = 0; i < files_.size(); ++i)
        if (files_[i].path == path) return i;
    return std::nullopt;
}

uint32_t SourceManager::add_inclusion(uint32_t file, InclusionKind kind, SourceLoc from) {
    inclusions_.push_back(Inclusion{file, kind, from});
    return static_cast<uint32_t>(inclusions_.size() - 1);
}

static void compute_line_starts(const SourceFile& f) {
    if (!f.line_starts.empty()) return;
    f.line_starts.push_back(0);
    for (uint32_t i = 0; i < f.text.size(); ++i)
        if (f.text[i] == '\n') f.line_starts.push_back(i + 1);
}

LineCol SourceManager::line_col(SourceLoc loc) const {
    const SourceFile& f = file_of(loc);
    compute_line_starts(f);
    auto it = std::upper_bound(f.line_starts.begin(), f.line_starts.end(), loc.offset);
    uint32_t line = static_cast<uint32_t>(it - f.line_starts.begin());  // >= 1
    return LineCol{line, loc.offset - f.line_starts[line - 1] + 1};
}

std::string_view SourceManager::line_text(SourceLoc loc) const {
    const SourceFile& f = file_of(loc);
    LineCol lc = line_col(loc);  // also computes line_starts
    size_t begin = f.line_starts[lc.line - 1];
    size_t end = f.text.find('\n', begin);
    if (end == std::string::npos) end = f.text.size();
    std::string_view line(f.text.data() + begin, end - begin);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    return line;
}

}  // namespace peabody
