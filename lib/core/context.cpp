#include "core/context.h"

#include <chrono>
#include <cstdio>

#include "core/error.h"

namespace lg {

Context::Context() { setThreads(0); }

void Context::setThreads(int threads) {
    threads_ = threads;
    if (threads > 0)
        arena_ = std::make_unique<tbb::task_arena>(threads);
    else
        arena_ = std::make_unique<tbb::task_arena>();  // all hardware threads
}

void Context::setLog(LogFn fn, LogLevel minLevel) {
    log_ = std::move(fn);
    minLevel_ = minLevel;
}

void Context::setProgress(ProgressFn fn) { progress_ = std::move(fn); }

void Context::log(LogLevel level, const std::string& message) const {
    if (!log_ || level < minLevel_) return;
    std::lock_guard<std::mutex> lock(callbackMutex_);
    log_(level, message.c_str());
}

bool Context::reportProgress(const char* stage, double fraction) const {
    if (!progress_) return true;
    std::lock_guard<std::mutex> lock(callbackMutex_);
    return progress_(stage, fraction);
}

void Context::checkMemory(double estimatedBytes, const std::string& what) const {
    if (memoryLimit_ == 0 || estimatedBytes <= double(memoryLimit_)) return;
    char text[160];
    std::snprintf(text, sizeof text, " would keep about %.1f MB, above the context's memory limit of %.1f MB",
                  estimatedBytes / 1e6, double(memoryLimit_) / 1e6);
    fail(Status::InvalidArgument, what + text);
}

namespace {
int64_t nowNanos() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}
constexpr int64_t kReportIntervalNanos = 20'000'000;  // 20 ms
}  // namespace

Progress::Progress(const Context& context, const char* stage, uint64_t totalWork)
    : context_(context), stage_(stage), total_(totalWork > 0 ? totalWork : 1) {
    lastReportNanos_.store(nowNanos(), std::memory_order_relaxed);
}

bool Progress::advance(uint64_t work) {
    if (cancelled()) return false;
    if (!context_.hasProgress()) return true;
    const uint64_t done = done_.fetch_add(work, std::memory_order_relaxed) + work;
    constexpr uint64_t kFinished = ~uint64_t(0);  // the 100% report has been made
    uint64_t next = nextReport_.load(std::memory_order_relaxed);
    if (next == kFinished) return !cancelled();
    const int64_t now = nowNanos();
    const bool due = done >= next || done >= total_ ||
                     now - lastReportNanos_.load(std::memory_order_relaxed) >= kReportIntervalNanos;
    // Only the thread that moves the report mark calls back.
    if (due && nextReport_.compare_exchange_strong(next, done >= total_ ? kFinished : done + total_ / 100 + 1)) {
        lastReportNanos_.store(now, std::memory_order_relaxed);
        if (!context_.reportProgress(stage_, std::min(1.0, double(done) / double(total_))))
            cancelled_.store(true, std::memory_order_relaxed);
    }
    return !cancelled();
}

void Progress::throwIfCancelled() const {
    if (cancelled()) fail(Status::Cancelled, std::string(stage_) + " was cancelled by the progress callback");
}

}  // namespace lg
