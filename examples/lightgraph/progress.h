// Progress of long library calls on stderr: a bar with an ETA when stderr is a terminal, a
// plain line every 10% otherwise (logs, farm jobs), nothing when quiet. And the library's log
// lines on stderr (attachLogPrinter).
#pragma once

#include <chrono>
#include <string>

#include "lightgraph.h"

class ProgressPrinter {
public:
    explicit ProgressPrinter(bool quiet);
    // Installs this printer as the context's progress callback.
    void attach(lg_context* context);

private:
    static int32_t callback(void* user, const char* stage, double fraction);
    void report(const char* stage, double fraction);

    bool quiet_, terminal_;
    std::string stage_;
    std::chrono::steady_clock::time_point start_;
    int lastDecile_ = -1;
};

// The library's log lines on stderr as "lightgraph: warning: ...": warnings and errors always,
// info too when `verbose` (the light caches', the probes', a skipped bake's). On a terminal the
// line first clears a progress bar, which redraws on its next report.
void attachLogPrinter(lg_context* context, bool verbose);
