// SIGINT, SIGTERM and SIGHUP during a render: stop cleanly instead of dying
// mid-write.
//
// While an InterruptGuard lives, the first of them only raises a
// flag; the renderer checks it between tiles and the frame loop between
// frames, so no output is left half-written and the command exits with
// 128 + the signal number. The handlers go back to the defaults after that
// first signal, so a second Ctrl-C kills at once as the user expects. A
// signal ignored when peabody started (SIGHUP under `nohup`, SIGINT for a
// shell's background job) stays ignored.
#pragma once

#include <atomic>

namespace peabody::cli {

class InterruptGuard {
public:
    InterruptGuard();
    ~InterruptGuard();
    InterruptGuard(const InterruptGuard&) = delete;
    InterruptGuard& operator=(const InterruptGuard&) = delete;

    const std::atomic<bool>& flag() const;
    bool interrupted() const { return flag().load(); }
    int signal_number() const;  // 0 while none has come

private:
    unsigned handled_ = 0;  // bit s: signal s is handled here
};

}  // namespace peabody::cli
