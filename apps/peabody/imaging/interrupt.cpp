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

// Ctrl-C, a scheduler's preemption, the terminal or the ssh session closing.
constexpr int kStopSignals[] = {SIGINT, SIGTERM, SIGHUP};

extern "C" void on_signal(int sig) {
    g_signal.store(sig);
    g_interrupted.store(true);
    for (int s : kStopSignals) std::signal(s, SIG_DFL);
}

// Whether `sig` was ignored when peabody started: `nohup` ignores SIGHUP,
// and a shell ignores SIGINT for the jobs it starts in the background, so
// that neither stops them; peabody keeps it so.
bool inherited_ignored(int sig) {
    struct sigaction current {};
    return sigaction(sig, nullptr, &current) == 0 && current.sa_handler == SIG_IGN;
}

}  // namespace

InterruptGuard::InterruptGuard() {
    g_interrupted.store(false);
    g_signal.store(0);
    for (int s : kStopSignals)
        if (!inherited_ignored(s)) {
            std::signal(s, on_signal);
            handled_ |= 1u << s;
        }
}

InterruptGuard::~InterruptGuard() {
    for (int s : kStopSignals)
        if (handled_ & (1u << s)) std::signal(s, SIG_DFL);
}

const std::atomic<bool>& InterruptGuard::flag() const { return g_interrupted; }

int InterruptGuard::signal_number() const { return g_signal.load(); }

}  // namespace peabody::cli
