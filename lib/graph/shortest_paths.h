// Least-occluded paths on a sparse, symmetric graph: minimising a sum of edge optical depths
// is maximising a product of transmittances, so Dijkstra per source replaces the original's
// O(n^3) max-product Floyd–Warshall (kept here as the test oracle). Pure C++, no volume.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

namespace lg {

struct GraphEdge {
    int32_t a, b;  // vertex indices, a < b
    float depth;   // non-negative optical depth (or density depth) of the edge
};

// Compressed adjacency of an undirected graph.
class SparseGraph {
public:
    SparseGraph() = default;
    SparseGraph(int vertexCount, const std::vector<GraphEdge>& edges);

    int vertexCount() const { return int(offsets_.size()) - 1; }
    // Neighbours of v are [begin(v), end(v)) of neighbours()/depths().
    int32_t begin(int v) const { return offsets_[v]; }
    int32_t end(int v) const { return offsets_[v + 1]; }
    const std::vector<int32_t>& neighbours() const { return neighbours_; }
    const std::vector<float>& depths() const { return depths_; }

private:
    std::vector<int32_t> offsets_{0};
    std::vector<int32_t> neighbours_;
    std::vector<float> depths_;
};

constexpr float kUnreachable = std::numeric_limits<float>::infinity();

// Reusable per-thread buffers for Dijkstra: distances and an indexed 4-ary heap that keeps
// each entry's key beside its vertex (no indirection when sifting) and each vertex's slot in it
// (or -1), so that relaxations decrease keys in place instead of piling up entries.
struct DijkstraScratch {
    struct Entry {
        double key;
        int32_t vertex;
    };
    std::vector<double> distance;
    std::vector<Entry> heap;
    std::vector<int32_t> slot;
};

// Least total depth from `source` to every vertex (kUnreachable when disconnected or farther
// than `maxDepth`; 0 at the source), written to `out` (resized to the vertex count).
void shortestDepths(const SparseGraph& graph, int source, std::vector<float>& out, DijkstraScratch& scratch,
                    double maxDepth = std::numeric_limits<double>::infinity());

// All pairs by Floyd–Warshall, row-major n x n, O(n^3): the oracle for tests.
std::vector<float> floydWarshall(const SparseGraph& graph);

// Number of connected components.
int connectedComponents(const SparseGraph& graph);

}  // namespace lg
