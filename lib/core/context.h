// Execution context: worker-thread count, logging and progress/cancellation for long calls.
// Owned by the API's lg_context; configuration is not thread-safe, use from calls is.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include <tbb/task_arena.h>

namespace lg {

enum class LogLevel : int32_t { Debug = 0, Info = 1, Warning = 2, Error = 3 };

using LogFn = std::function<void(LogLevel, const char*)>;
// Returns true to continue, false to cancel.
using ProgressFn = std::function<bool(const char* stage, double fraction)>;

class Context {
public:
    Context();

    void setThreads(int threads);  // 0 = all hardware threads
    int threads() const { return threads_; }
    int concurrency() const { return arena_->max_concurrency(); }  // worker threads a call may use
    void setLog(LogFn fn, LogLevel minLevel);
    void setProgress(ProgressFn fn);
    // Largest memory (bytes) a call may plan to keep; 0 = no limit.
    void setMemoryLimit(uint64_t bytes) { memoryLimit_ = bytes; }
    // Throws InvalidArgument naming `what` and the estimate when it exceeds the limit.
    void checkMemory(double estimatedBytes, const std::string& what) const;

    void log(LogLevel level, const std::string& message) const;
    bool hasProgress() const { return bool(progress_); }
    // Serialised call of the progress callback; returns false when the user cancels.
    bool reportProgress(const char* stage, double fraction) const;

    // Runs `work` inside this context's thread arena, so TBB algorithms use its thread count.
    template <typename F>
    void run(F&& work) const {
        arena_->execute(std::forward<F>(work));
    }

private:
    int threads_ = 0;
    std::unique_ptr<tbb::task_arena> arena_;
    LogFn log_;
    LogLevel minLevel_ = LogLevel::Warning;
    ProgressFn progress_;
    uint64_t memoryLimit_ = 0;
    mutable std::mutex callbackMutex_;
};

// Progress of one long call, shared by its worker threads. Reports every 1% of the work and at
// least every 20 ms while work advances, so that a cancel takes effect quickly even in long
// stages; once cancelled, every later check says so (the caller throws Status::Cancelled).
class Progress {
public:
    Progress(const Context& context, const char* stage, uint64_t totalWork);
    // Adds finished work; returns false once the user has cancelled.
    bool advance(uint64_t work);
    bool cancelled() const { return cancelled_.load(std::memory_order_relaxed); }
    // Throws Status::Cancelled if cancelled.
    void throwIfCancelled() const;

private:
    const Context& context_;
    const char* stage_;
    uint64_t total_;
    std::atomic<uint64_t> done_{0};
    std::atomic<uint64_t> nextReport_{0};
    std::atomic<int64_t> lastReportNanos_{0};
    std::atomic<bool> cancelled_{false};
};

}  // namespace lg
