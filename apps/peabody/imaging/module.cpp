// The imaging module's entry point: the table of its commands
// (imaging_module.h). It is the only symbol the module exports.
#include "core/version.h"
#include "imaging_module.h"

namespace {

using namespace peabody::cli;

const ImagingCommands kCommands{
    peabody::kVersion,   imaging_options_layout(), run_render, run_contact_sheet, run_golden_record, run_golden_check,
    run_relight,
};

}  // namespace

extern "C" __attribute__((visibility("default"))) const ImagingCommands* peabody_imaging_commands() {
    return &kCommands;
}
