// What the layout check of a .vdb (lib/volume/vdb_layout.cpp) costs within lg_volume_open,
// which runs it before OpenVDB reads any tree: best of five each, same run, warm page cache.
// Usage: bench_vdb_layout FILE.vdb
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <limits>

#include "lightgraph.h"
#include "volume/vdb_layout.h"

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: bench_vdb_layout FILE.vdb\n");
        return 2;
    }
    lg_context* context = nullptr;
    lg_context_create(&context);
    using clock = std::chrono::steady_clock;
    double check = std::numeric_limits<double>::infinity(), open = check;
    for (int run = 0; run < 5; ++run) {
        const auto t0 = clock::now();
        lg_volume* volume = nullptr;
        if (lg_volume_open(context, argv[1], nullptr, &volume) != LG_OK) {
            std::fprintf(stderr, "%s\n", lg_last_error());
            return 1;
        }
        const auto t1 = clock::now();
        lg::checkVdbLayout(argv[1]);
        const auto t2 = clock::now();
        lg_volume_release(volume);
        open = std::min(open, std::chrono::duration<double>(t1 - t0).count());
        check = std::min(check, std::chrono::duration<double>(t2 - t1).count());
    }
    std::printf("%s: lg_volume_open %.4f s, of which the layout check %.4f s (%.0f%%)\n", argv[1], open, check,
                100 * check / open);
    lg_context_release(context);
    return 0;
}
