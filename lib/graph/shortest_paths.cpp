#include "graph/shortest_paths.h"

#include <algorithm>
#include <functional>
#include <numeric>

namespace lg {

SparseGraph::SparseGraph(int vertexCount, const std::vector<GraphEdge>& edges) {
    offsets_.assign(size_t(vertexCount) + 1, 0);
    for (const GraphEdge& e : edges) {
        ++offsets_[e.a + 1];
        ++offsets_[e.b + 1];
    }
    std::partial_sum(offsets_.begin(), offsets_.end(), offsets_.begin());
    neighbours_.resize(offsets_.back());
    depths_.resize(offsets_.back());
    std::vector<int32_t> fill(offsets_.begin(), offsets_.end() - 1);
    for (const GraphEdge& e : edges) {
        neighbours_[fill[e.a]] = e.b;
        depths_[fill[e.a]++] = e.depth;
        neighbours_[fill[e.b]] = e.a;
        depths_[fill[e.b]++] = e.depth;
    }
}

void shortestDepths(const SparseGraph& graph, int source, std::vector<float>& out, DijkstraScratch& scratch,
                    double maxDepth) {
    const int n = graph.vertexCount();
    std::vector<double>& dist = scratch.distance;
    dist.assign(size_t(n), std::numeric_limits<double>::infinity());
    auto& heap = scratch.heap;  // min-heap of (distance, vertex) with lazy deletion
    heap.clear();
    const auto later = std::greater<std::pair<double, int32_t>>();
    dist[source] = 0;
    heap.push_back({0.0, source});
    const auto& nbr = graph.neighbours();
    const auto& dep = graph.depths();
    while (!heap.empty()) {
        std::pop_heap(heap.begin(), heap.end(), later);
        const auto [d, v] = heap.back();
        heap.pop_back();
        if (d > dist[v]) continue;  // stale entry
        for (int32_t k = graph.begin(v); k < graph.end(v); ++k) {
            const double nd = d + double(dep[k]);
            const int32_t w = nbr[k];
            if (nd < dist[w] && nd <= maxDepth) {
                dist[w] = nd;
                heap.push_back({nd, w});
                std::push_heap(heap.begin(), heap.end(), later);
            }
        }
    }
    out.resize(size_t(n));
    for (int v = 0; v < n; ++v) out[v] = float(dist[v]);
}

std::vector<float> floydWarshall(const SparseGraph& graph) {
    const size_t n = size_t(graph.vertexCount());
    std::vector<double> d(n * n, std::numeric_limits<double>::infinity());
    for (size_t v = 0; v < n; ++v) {
        d[v * n + v] = 0;
        for (int32_t k = graph.begin(int(v)); k < graph.end(int(v)); ++k) {
            const size_t w = size_t(graph.neighbours()[k]);
            d[v * n + w] = std::min(d[v * n + w], double(graph.depths()[k]));
        }
    }
    for (size_t k = 0; k < n; ++k)
        for (size_t i = 0; i < n; ++i) {
            const double dik = d[i * n + k];
            if (dik == std::numeric_limits<double>::infinity()) continue;
            for (size_t j = 0; j < n; ++j) d[i * n + j] = std::min(d[i * n + j], dik + d[k * n + j]);
        }
    return std::vector<float>(d.begin(), d.end());
}

int connectedComponents(const SparseGraph& graph) {
    const int n = graph.vertexCount();
    std::vector<int32_t> parent(static_cast<size_t>(n));
    std::iota(parent.begin(), parent.end(), 0);
    const auto root = [&](int32_t v) {
        while (parent[v] != v) v = parent[v] = parent[parent[v]];
        return v;
    };
    int components = n;
    for (int v = 0; v < n; ++v)
        for (int32_t k = graph.begin(v); k < graph.end(v); ++k) {
            const int32_t a = root(v), b = root(graph.neighbours()[k]);
            if (a != b) {
                parent[std::max(a, b)] = std::min(a, b);
                --components;
            }
        }
    return components;
}

}  // namespace lg
