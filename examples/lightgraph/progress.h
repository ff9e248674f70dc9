// Progress of long library calls on stderr: a bar with an ETA when stderr is a terminal, a
// plain line every 10% otherwise (logs, farm jobs), nothing when quiet.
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
