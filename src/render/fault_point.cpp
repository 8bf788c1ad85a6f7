#include "render/fault_point.h"

#include <signal.h>

#include <cstdlib>
#include <cstring>
#include <string>

namespace peabody {

void fault_point(const char* point, int frame) {
    const char* spec = std::getenv("PEABODY_TEST_STOP_AT");
    if (!spec) return;
    const std::string want = std::string(point) + ":" + std::to_string(frame);
    if (want != spec) return;
    // Once: after the stop the variable no longer matches, so a frame's
    // second output (or a resumed frame) runs on.
    ::unsetenv("PEABODY_TEST_STOP_AT");
    ::raise(SIGSTOP);
}

}  // namespace peabody
