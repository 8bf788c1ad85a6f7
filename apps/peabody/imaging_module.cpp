#include "imaging_module.h"

#include <dlfcn.h>
#include <elf.h>
#include <fmt/format.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <vector>

#include "core/error.h"
#include "core/version.h"

namespace peabody::cli {

namespace fs = std::filesystem;

namespace {

// The folder of the running executable, through /proc/self/exe, so that a
// peabody copied or installed anywhere finds its own module, not one on a
// search path.
fs::path executable_folder() {
    std::error_code ec;
    fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    return ec ? fs::path() : exe.parent_path();
}

// Why the file at `path` is not a whole shared object, or empty. The dynamic
// loader maps each of its segments as the headers say; a file cut short (a
// copy or a download that stopped) has segments reaching past its end, and
// touching those kills the process with SIGBUS inside dlopen instead of
// failing it.
std::string cut_short(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::error_code ec;
    const uintmax_t size = fs::file_size(path, ec);
    Elf64_Ehdr header{};
    if (!in || ec || !in.read(reinterpret_cast<char*>(&header), sizeof header))
        return "it is shorter than an ELF header";
    // Not ELF at all: dlopen says so itself ("invalid ELF header").
    if (std::memcmp(header.e_ident, ELFMAG, SELFMAG) != 0 || header.e_ident[EI_CLASS] != ELFCLASS64) return {};
    if (header.e_phentsize != sizeof(Elf64_Phdr) || header.e_phoff > size ||
        header.e_phnum > (size - header.e_phoff) / sizeof(Elf64_Phdr))
        return fmt::format("its program headers lie past its end ({} bytes)", size);
    in.seekg(static_cast<std::streamoff>(header.e_phoff));
    for (unsigned i = 0; i < header.e_phnum; ++i) {
        Elf64_Phdr segment{};
        if (!in.read(reinterpret_cast<char*>(&segment), sizeof segment)) return "its program headers cannot be read";
        if (segment.p_type == PT_LOAD && (segment.p_offset > size || segment.p_filesz > size - segment.p_offset))
            return fmt::format("it is cut short: {} bytes, where its contents reach byte {}", size,
                               segment.p_offset + segment.p_filesz);
    }
    return {};
}

}  // namespace

const ImagingCommands* load_imaging_commands() {
    const fs::path here = executable_folder();
    // PEABODY_MODULE_DIR is the installed module folder relative to the
    // installed executable's (CMakeLists.txt), e.g. ../lib/peabody.
    const std::vector<fs::path> candidates = {here / kImagingModuleName,
                                              here / PEABODY_MODULE_DIR / kImagingModuleName};
    std::string tried;
    for (const fs::path& path : candidates) {
        std::error_code ec;
        if (!fs::exists(path, ec)) {
            tried += (tried.empty() ? "" : ", ") + path.lexically_normal().string();
            continue;
        }
        if (const std::string why = cut_short(path); !why.empty())
            throw Error(fmt::format("cannot load the image module {}: {}; reinstall peabody", path.string(), why));
        void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (!handle) throw Error(fmt::format("cannot load the image module {}: {}", path.string(), dlerror()));
        using Entry = const ImagingCommands* (*)();
        auto entry = reinterpret_cast<Entry>(dlsym(handle, "peabody_imaging_commands"));
        const ImagingCommands* commands = entry ? entry() : nullptr;
        std::string mismatch;
        if (!commands) mismatch = "it has no command table";
        else if (std::string(commands->version) != kVersion) mismatch = std::string("it is from peabody ") + commands->version;
        else if (commands->options_layout != imaging_options_layout()) mismatch = "it is from another build of this version";
        if (!mismatch.empty())
            throw Error(fmt::format("the image module {} is not from this build of peabody {} ({}); reinstall peabody",
                                    path.string(), kVersion, mismatch));
        // The module stays loaded until the process ends.
        return commands;
    }
    throw Error(fmt::format("the image module ({}) is missing; looked for {}", kImagingModuleName, tried));
}

}  // namespace peabody::cli
