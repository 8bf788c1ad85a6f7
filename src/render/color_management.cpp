#include "render/color_management.h"

#include <cstdlib>
#include <sstream>

#include <fmt/format.h>

#include "core/error.h"
#include "render/builtin_ocio_config.h"

namespace peabody {

ColorConfig load_color_config() {
    const char* env = std::getenv("OCIO");
    if (env && *env) return ColorConfig{OCIO::Config::CreateFromFile(env), fmt::format("$OCIO ({})", env)};
    std::istringstream text(kBuiltinOcioConfig);
    return ColorConfig{OCIO::Config::CreateFromStream(text), "peabody's built-in config"};
}

std::string display_list(const OCIO::ConstConfigRcPtr& config) {
    std::string s;
    for (int d = 0; d < config->getNumDisplays(); ++d) {
        const char* display = config->getDisplay(d);
        s += fmt::format("{}{} (views:", d ? "; " : "", display);
        for (int v = 0; v < config->getNumViews(display); ++v) s += fmt::format(" {}", config->getView(display, v));
        s += ")";
    }
    return s;
}

OCIO::ConstCPUProcessorRcPtr display_processor(const std::string& display_name, const std::string& view_name,
                                               std::string* encoding) {
    try {
        ColorConfig cc = load_color_config();
        const std::string display = display_name.empty() ? cc.config->getDefaultDisplay() : display_name;
        bool found = false;
        for (int d = 0; d < cc.config->getNumDisplays(); ++d) found |= display == cc.config->getDisplay(d);
        if (!found)
            throw input_error(
                fmt::format("display '{}' is not in {}; it has: {}", display, cc.origin, display_list(cc.config)));
        const std::string view = view_name.empty() ? cc.config->getDefaultView(display.c_str()) : view_name;
        found = false;
        for (int v = 0; v < cc.config->getNumViews(display.c_str()); ++v)
            found |= view == cc.config->getView(display.c_str(), v);
        if (!found)
            throw input_error(fmt::format("view '{}' is not a view of display '{}' in {}; it has: {}", view, display,
                                          cc.origin, display_list(cc.config)));
        if (encoding) *encoding = cc.config->getDisplayViewColorSpaceName(display.c_str(), view.c_str());
        OCIO::ConstProcessorRcPtr p = cc.config->getProcessor(OCIO::ROLE_SCENE_LINEAR, display.c_str(), view.c_str(),
                                                               OCIO::TRANSFORM_DIR_FORWARD);
        return p->getDefaultCPUProcessor();
    } catch (const OCIO::Exception& e) {
        throw input_error(fmt::format("OpenColorIO: {}", e.what()));
    }
}

}  // namespace peabody
