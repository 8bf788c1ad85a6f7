#include "interrupt.h"

#include <csignal>

namespace peabody::cli {

namespace {

// A signal handler can reach nothing but globals: these two are the only
// global state in peabody, and only the handler writes them.
std::atomic<bool> g_interrupted{false};
std::atomic<int> g_signal{0};
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<int>::is_always_lock_free,
              "lock-free atomics are safe to write from a signal handler");

extern "C" void on_signal(int sig) {
    g_signal.store(sig);
    g_interrupted.store(true);
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
}

}  // namespace

InterruptGuard::InterruptGuard() {
    g_interrupted.store(false);
    g_signal.store(0);
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
}

InterruptGuard::~InterruptGuard() {
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
}

const std::atomic<bool>& InterruptGuard::flag() const { return g_interrupted; }

int InterruptGuard::signal_number() const { return g_signal.load(); }

}  // namespace peabody::cli
