// Source text and positions.
//
// Every syntax node and description entity carries a SourceLoc: which read of
// which file (an "inclusion") and a byte offset into that file's text. Line and
// column are computed only when a diagnostic is printed. One file read several
// times (included twice, a figure file instantiated twice) has one SourceFile
// but one Inclusion per read, so diagnostics can show the chain of includes.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace peabody {

struct SourceLoc {
    static constexpr uint32_t kNone = UINT32_MAX;
    uint32_t inclusion = kNone;  // index into SourceManager inclusions
    uint32_t offset = 0;         // byte offset in the file's text
    bool valid() const { return inclusion != kNone; }
};

// How a file came to be read; shown in the "in file ... from" chain.
enum class InclusionKind { Root, Include, FigureFile, PostureFile, MotionGroupFile, Psurf };

struct SourceFile {
    std::string path;  // as opened (resolved) path
    std::string text;
    // Byte offset of each line's first char; computed on first use, since most
    // files (a big psurf above all) never need a line number.
    mutable std::vector<uint32_t> line_starts;
};

struct Inclusion {
    uint32_t file = 0;  // index into files
    InclusionKind kind = InclusionKind::Root;
    SourceLoc from;  // where it was named; invalid for the root file
};

struct LineCol {
    uint32_t line = 1;  // 1-based
    uint32_t col = 1;   // 1-based, in bytes
};

// Owns the text of every file read during one load. Not thread-safe; one per load.
class SourceManager {
public:
    // Adds a file's text (already read) and returns its file index. The same path
    // added twice returns the same index without replacing the text.
    uint32_t add_file(std::string path, std::string text);
    std::optional<uint32_t> find_file(std::string_view path) const;

    uint32_t add_inclusion(uint32_t file, InclusionKind kind, SourceLoc from);

    const SourceFile& file(uint32_t index) const { return files_[index]; }
    const SourceFile& file_of(SourceLoc loc) const { return files_[inclusions_[loc.inclusion].file]; }
    const Inclusion& inclusion(uint32_t index) const { return inclusions_[index]; }
    size_t inclusion_count() const { return inclusions_.size(); }

    LineCol line_col(SourceLoc loc) const;
    // The text of the line containing loc, without its newline.
    std::string_view line_text(SourceLoc loc) const;

private:
    std::vector<SourceFile> files_;
    std::vector<Inclusion> inclusions_;
};

}  // namespace peabody
