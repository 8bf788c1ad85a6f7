// Colour management for display-referred output: the OpenColorIO config
// ($OCIO when set, else the one compiled into peabody,
// src/render/ocio/config.ocio) and its scene_linear -> display/view
// processor. One place, so image files and contact sheets cannot drift apart.
#pragma once

#include <OpenColorIO/OpenColorIO.h>

#include <string>

namespace peabody {

namespace OCIO = OCIO_NAMESPACE;

struct ColorConfig {
    OCIO::ConstConfigRcPtr config;
    std::string origin;  // where it came from, for messages
};

// Throws OCIO::Exception when $OCIO names a broken config.
ColorConfig load_color_config();

// "sRGB (views: Standard Raw); ..." for messages.
std::string display_list(const OCIO::ConstConfigRcPtr& config);

// The processor from scene_linear to `display` and `view` (empty: the
// config's defaults); `encoding` gets the colour space the view produces,
// for file metadata. Throws an input Error naming what exists when the
// config has no such display or view, or when it cannot be read.
OCIO::ConstCPUProcessorRcPtr display_processor(const std::string& display, const std::string& view,
                                               std::string* encoding = nullptr);

}  // namespace peabody
