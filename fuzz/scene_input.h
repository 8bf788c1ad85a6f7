// The multi-file input of the fuzz targets that load whole scenes (parser,
// render; docs/fuzzing.md "Input of the parser and render targets"): a main
// environment, then any number of further files, each started by a line of
// its own
//
//     #### NAME
//
// i.e. "\n#### NAME\n" (or "#### NAME\n" at the very start of the input,
// which then has an empty main file). NAME is relative to the main file's
// folder and may climb out of it once ("../props/desk.fig"); a folder "lib"
// beside that one is on the -I search path ("../lib/x.env" is also found as
// "x.env"). Example:
//
//     include "a.env";
//     figure ["t.fig"] f;
//     #### a.env
//     x = 1cm;
//     #### t.fig
//     figure { segment s { psurf = "cube.pss"; site base->location = trans(0,0,0); } }
//     #### cube.pss
//     0 0 0 1 0 0 0 1 0 ;; 1 2 3; ;;
//
// Includes, figure, posture and motion group files are read through a
// MemoryFiles provider. The loader finds psurfs through the provider too, but
// load_psurf_file reads them (and the .bps beside a .pss) from the disk only,
// so every file is also written to a private temporary folder, under the same
// absolute path the provider serves it from, with modification times in input
// order (a later file is newer, so "x.pss" then "x.bps" selects the bps and
// the reverse order the text, deterministically).
#pragma once

#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "core/file_search.h"
#include "core/loader.h"

namespace peabody::fuzz {

struct InputFile {
    std::string name;  // relative to the main file's folder, as written
    std::string_view text;
};

// Splits the input at lines starting with "#### " (at most 32 files, the
// last one taking the rest). The first part is the main file, "main.env".
std::vector<InputFile> split_input(std::string_view in);

// The private folder one fuzzing process writes its inputs' files into:
// <tmp>/peabody-TARGET-fuzz.PID ($TMPDIR, else /tmp). A crash, timeout or
// out-of-memory ends the process without running destructors, so creating
// one first removes the folders of processes that are gone.
class ScratchFolder {
public:
    explicit ScratchFolder(std::string_view target);  // aborts when it cannot be created
    ~ScratchFolder();
    ScratchFolder(const ScratchFolder&) = delete;
    ScratchFolder& operator=(const ScratchFolder&) = delete;

    const std::string& root() const { return root_; }
    void clear() const;  // empties it, before each input

private:
    std::string root_;
};

// MemoryFiles, plus the folders its files imply (MemoryFiles reports none),
// so that naming a folder ("include \"sub\";" beside "sub/a.env") reaches the
// loader's "is a directory" handling as it would on the disk.
class FuzzFiles final : public FileProvider {
public:
    void add(const std::string& path, std::string text);
    bool is_file(const std::string& path) const override { return memory_.is_file(path); }
    bool is_directory(const std::string& path) const override;
    std::variant<std::string, FileReadError> read(const std::string& path, uint64_t max_bytes) const override;
    std::string identity(const std::string& path) const override { return memory_.identity(path); }

private:
    MemoryFiles memory_;
    std::set<std::string> folders_;
};

// One input's files, served from memory and written under the scratch
// folder: ROOT/scene/main.env and the others where their names place them
// (names keep only A-Z a-z 0-9 . _ - /, other bytes become _; a name that
// would leave ROOT, names the main file or a folder already implied is
// dropped).
struct SceneInput {
    std::vector<InputFile> files;  // files[0] is the main file
    std::string main_path;         // ROOT/scene/main.env
    std::string lib_dir;           // ROOT/lib, on the -I search path
    FuzzFiles provider;

    // Reads the environment the way the targets load it: through the
    // provider, `lib` on the search path, psurfs read. The options point into
    // this input.
    LoadOptions load_options() const;
};

// Splits `data`, empties `scratch` and places every file of the input.
SceneInput place_input(std::string_view data, const ScratchFolder& scratch);

// PEABODY_FUZZ_VERBOSE=1 (anything but empty or "0"): print each input's
// diagnostics and a summary, to see what a reproducer or a seed does.
bool verbose_from_environment();

}  // namespace peabody::fuzz
