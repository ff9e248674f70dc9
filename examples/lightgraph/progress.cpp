#include "progress.h"

#include <unistd.h>

#include <cstdio>

ProgressPrinter::ProgressPrinter(bool quiet) : quiet_(quiet), terminal_(isatty(STDERR_FILENO) != 0) {}

void ProgressPrinter::attach(lg_context* context) {
    if (!quiet_) lg_context_set_progress_callback(context, &ProgressPrinter::callback, this);
}

int32_t ProgressPrinter::callback(void* user, const char* stage, double fraction) {
    static_cast<ProgressPrinter*>(user)->report(stage, fraction);
    return 0;
}

void ProgressPrinter::report(const char* stage, double fraction) {
    const auto now = std::chrono::steady_clock::now();
    if (stage_ != stage) {  // a new stage starts its own bar and clock
        stage_ = stage;
        start_ = now;
        lastDecile_ = -1;
    }
    if (!terminal_) {
        const int decile = int(fraction * 10);
        if (decile == lastDecile_) return;
        lastDecile_ = decile;
        std::fprintf(stderr, "%s: %d%%\n", stage, decile * 10);
        return;
    }
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double eta = fraction > 0.01 ? elapsed * (1 - fraction) / fraction : 0;
    constexpr int kWidth = 30;
    const int filled = int(fraction * kWidth);
    std::fprintf(stderr, "\r%-6s [%.*s%*s] %3.0f%%  ETA %5.1fs", stage, filled, "##############################",
                 kWidth - filled, "", fraction * 100, eta);
    if (fraction >= 1) std::fprintf(stderr, "\n");
}

namespace {
void printLog(void* user, int32_t level, const char* message) {
    const bool terminal = user != nullptr;
    const char* kind = level >= LG_LOG_ERROR ? "error" : level >= LG_LOG_WARNING ? "warning" : "info";
    std::fprintf(stderr, "%slightgraph: %s: %s\n", terminal ? "\r\033[K" : "", kind, message);
}
}  // namespace

void attachLogPrinter(lg_context* context, bool verbose) {
    static int terminalMarker = 0;  // a non-null user pointer says "stderr is a terminal"
    lg_context_set_log_callback(context, &printLog, isatty(STDERR_FILENO) ? &terminalMarker : nullptr,
                                verbose ? LG_LOG_INFO : LG_LOG_WARNING);
}
