// The commands that read or write images (render, contact-sheet, golden,
// relight) live in a module of their own, loaded only when one of them runs.
// Everything else peabody does (check, inspect, fmt, posture, bps, limits,
// --help, --version) then starts without loading Embree, OpenImageIO,
// OpenColorIO, OpenEXR or TBB: those bring some 260 shared libraries, whose
// loading alone took a fifth of a second per command.
//
// The executable parses the command line (every option is defined on its
// side, so help and usage errors need no module) and hands the parsed options
// to the module through the table below.
#pragma once

#include <cstddef>

#include "contact_sheet_command.h"
#include "golden_command.h"
#include "relight_command.h"
#include "render_command.h"
#include "shot_scene.h"

namespace peabody::cli {

// The module and the executable are built together from one tree; the table
// carries what they must agree on, so that a module left over from another
// build is refused rather than handed options of another layout.
struct ImagingCommands {
    const char* version;  // kVersion of the module's build
    size_t options_layout;  // imaging_options_layout() of the module's build
    int (*render)(const RenderOptions&, ShotScene&);
    int (*contact_sheet)(const ContactSheetCliOptions&);
    int (*golden_record)(const GoldenOptions&);
    int (*golden_check)(const GoldenOptions&);
    int (*relight)(const RelightCliOptions&);
};

// A fingerprint of the option structures' layout, the same on both sides of
// one build.
constexpr size_t imaging_options_layout() {
    return sizeof(RenderOptions) * 1000003u ^ sizeof(ContactSheetCliOptions) * 10007u ^ sizeof(GoldenOptions) * 101u ^
           sizeof(RelightCliOptions) ^ sizeof(ImagingCommands) << 20 ^ sizeof(ShotScene) << 24;
}

// The file name of the module, and the folder it is installed in relative to
// the executable's folder (beside it in a build tree).
constexpr const char* kImagingModuleName = "peabody-imaging.so";

// Loads the module and returns its table; throws an Error saying why it
// cannot be loaded (missing, or from another build). The module is looked
// for beside the executable (a build tree), then in the installed module
// folder.
const ImagingCommands* load_imaging_commands();

}  // namespace peabody::cli

// The module's one exported symbol.
extern "C" const peabody::cli::ImagingCommands* peabody_imaging_commands();
