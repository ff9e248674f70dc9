/* Shared by the benchmark programs: a status check that exits, and a monotonic clock. */
#ifndef LG_BENCH_UTIL_H
#define LG_BENCH_UTIL_H

#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "lightgraph.h"

#define CHECK(call)                                                                               \
    do {                                                                                          \
        lg_status s_ = (call);                                                                    \
        if (s_ != LG_OK) {                                                                        \
            fprintf(stderr, "%s failed: %s: %s\n", #call, lg_status_string(s_), lg_last_error()); \
            exit(1);                                                                              \
        }                                                                                         \
    } while (0)

static inline double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

#endif
