#include "core/context.h"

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

Progress::Progress(const Context& context, const char* stage, uint64_t totalWork)
    : context_(context), stage_(stage), total_(totalWork > 0 ? totalWork : 1) {}

bool Progress::advance(uint64_t work) {
    if (cancelled()) return false;
    if (!context_.hasProgress()) return true;
    const uint64_t done = done_.fetch_add(work, std::memory_order_relaxed) + work;
    uint64_t next = nextReport_.load(std::memory_order_relaxed);
    // Only the thread that moves the report mark calls back: at most ~100 calls per stage.
    if (done >= next || done >= total_) {
        const uint64_t step = total_ / 100 + 1;
        if (nextReport_.compare_exchange_strong(next, done + step)) {
            if (!context_.reportProgress(stage_, std::min(1.0, double(done) / double(total_))))
                cancelled_.store(true, std::memory_order_relaxed);
        }
    }
    return !cancelled();
}

void Progress::throwIfCancelled() const {
    if (cancelled()) fail(Status::Cancelled, std::string(stage_) + " was cancelled by the progress callback");
}

}  // namespace lg
