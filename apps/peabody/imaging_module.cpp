#include "imaging_module.h"

#include <dlfcn.h>
#include <fmt/format.h>

#include <filesystem>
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
