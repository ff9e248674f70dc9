// Least-occluded paths on a sparse, symmetric graph: minimising a sum of edge optical depths
// is maximising a product of transmittances, so Dijkstra per source replaces the original's
// O(n^3) max-product Floyd–Warshall (kept here as the test oracle). Pure C++, no volume.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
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

// Position of the pair (i, j), i < j, in an n-vertex triangle packed by rows.
inline size_t packedPairIndex(size_t n, size_t i, size_t j) { return i * n - i * (i + 1) / 2 + (j - i - 1); }

// Buffers for allPairsDepths, reusable across graphs.
struct AllPairsScratch {
    std::vector<double> rows;  // the packed triangle so far, in double: reused rows must not compound float rounding
    std::vector<double> best;  // the current source's row
    std::vector<int32_t> touched;
    DijkstraScratch dijkstra;
};

// Least total depth for every pair i < j, packed by rows (packedPairIndex), kUnreachable beyond
// `maxDepth`. Equal to shortestDepths from every source, found with far less work: sources run
// in increasing order, and the search from s treats every earlier vertex v < s, whose row is
// known, as a portal: reaching v optimally settles d(s,v) + d(v,x) for every x > s at once
// (one vectorised row), so the search goes on only where no portal has already given a vertex
// its distance. `sourceDone(sources finished)` runs after each source; returning false stops
// the solve, and the function returns false (leaving `packed` incomplete).
bool allPairsDepths(const SparseGraph& graph, double maxDepth, std::vector<float>& packed, AllPairsScratch& scratch,
                    const std::function<bool(size_t)>& sourceDone = {});

// All pairs by Floyd–Warshall, row-major n x n, O(n^3): the oracle for tests.
std::vector<float> floydWarshall(const SparseGraph& graph);

// Number of connected components.
int connectedComponents(const SparseGraph& graph);

}  // namespace lg
