// A check of an OpenVDB file's layout before OpenVDB reads it. OpenVDB 10 trusts the chunk sizes
// a file claims: io::bloscFromStream reads a claimed uncompressed chunk into a node's buffer
// before comparing the sizes (a heap overflow on a corrupt file; tests/fuzz/regressions), and a
// compressed chunk's claimed size is allocated as is. So this walks each grid's nodes the way
// OpenVDB will read them and checks every claimed size against what the node holds and what
// the grid has left, reading no voxel data.
#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace lg {

struct VdbLayout {
    // Names (as written and as unique names) of grids whose trees were not checked: other value
    // types, point grids, instances, grids not asked for. Their trees must not be read.
    std::set<std::string> unchecked;
    bool checked(const std::string& grid) const { return unchecked.count(grid) == 0; }

    // The nodes each checked grid's tree holds (by both names): what reading it allocates, so a
    // reader that knows how large a grid can be refuses a larger one before reading it.
    struct Nodes {
        uint64_t leaves = 0, internal = 0;  // leaf nodes (8³); internal nodes (16³ and 32³)
    };
    std::map<std::string, Nodes> nodes;

    // The most nodes a grid holds whose values lie in the index box [lo, hi] (inclusive): the
    // leaves (8³) and internal nodes (128³, 4096³) the box touches.
    static Nodes covering(const int64_t lo[3], const int64_t hi[3]) {
        const auto blocks = [](int64_t from, int64_t to, int64_t size) {
            const auto down = [size](int64_t v) { return v >= 0 ? v / size : -((-v + size - 1) / size); };
            return uint64_t(down(to) - down(from) + 1);
        };
        Nodes most{1, 0};
        uint64_t lower = 1, upper = 1;
        for (int a = 0; a < 3; ++a) {
            most.leaves *= blocks(lo[a], hi[a], 8);
            lower *= blocks(lo[a], hi[a], 128);
            upper *= blocks(lo[a], hi[a], 4096);
        }
        most.internal = lower + upper;
        return most;
    }
};

// Checks the file's header, descriptors and every grid's metadata, and walks the trees of the
// grids named in `trees` (all grids if empty) that it knows: scalar and vec3 values of the
// standard 5-4-3 tree. Throws Status::Format naming the grid and the fault, Status::Io if the
// file cannot be opened ("cannot open '<path>' for reading").
VdbLayout checkVdbLayout(const std::string& path, const std::vector<std::string>& trees = {});

}  // namespace lg
