#include "graph/shortest_paths.h"

#include <algorithm>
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

namespace {

// Min-heap of (key, vertex) entries, 4 children per node.
class IndexedHeap {
public:
    using Entry = DijkstraScratch::Entry;
    IndexedHeap(std::vector<Entry>& heap, std::vector<int32_t>& slot) : heap_(heap), slot_(slot) { heap_.clear(); }
    bool empty() const { return heap_.empty(); }
    // Inserts v with `key`, or lowers its key if it is already in the heap.
    void pushOrDecrease(int32_t v, double key) {
        int32_t i = slot_[v];
        if (i < 0) {
            i = int32_t(heap_.size());
            heap_.push_back({key, v});
        }
        up(i, {key, v});
    }
    Entry pop() {
        const Entry top = heap_[0];
        slot_[top.vertex] = -1;
        const Entry last = heap_.back();
        heap_.pop_back();
        if (!heap_.empty()) down(0, last);
        return top;
    }

private:
    void place(int32_t i, const Entry& e) {
        heap_[size_t(i)] = e;
        slot_[e.vertex] = i;
    }
    void up(int32_t i, Entry e) {
        while (i > 0) {
            const int32_t parent = (i - 1) / 4;
            if (!(e.key < heap_[size_t(parent)].key)) break;
            place(i, heap_[size_t(parent)]);
            i = parent;
        }
        place(i, e);
    }
    void down(int32_t i, Entry e) {
        const int32_t n = int32_t(heap_.size());
        for (;;) {
            const int32_t first = 4 * i + 1;
            if (first >= n) break;
            int32_t best = first;
            const int32_t last = std::min(first + 4, n);
            for (int32_t c = first + 1; c < last; ++c)
                if (heap_[size_t(c)].key < heap_[size_t(best)].key) best = c;
            if (!(heap_[size_t(best)].key < e.key)) break;
            place(i, heap_[size_t(best)]);
            i = best;
        }
        place(i, e);
    }

    std::vector<Entry>& heap_;
    std::vector<int32_t>& slot_;
};

}  // namespace

void shortestDepths(const SparseGraph& graph, int source, std::vector<float>& out, DijkstraScratch& scratch,
                    double maxDepth) {
    const int n = graph.vertexCount();
    std::vector<double>& dist = scratch.distance;
    dist.assign(size_t(n), std::numeric_limits<double>::infinity());
    scratch.slot.assign(size_t(n), -1);
    IndexedHeap heap(scratch.heap, scratch.slot);
    dist[source] = 0;
    heap.pushOrDecrease(source, 0.0);
    const int32_t* nbr = graph.neighbours().data();
    const float* dep = graph.depths().data();
    while (!heap.empty()) {
        const auto [d, v] = heap.pop();
        for (int32_t k = graph.begin(v); k < graph.end(v); ++k) {
            const double nd = d + double(dep[k]);
            const int32_t w = nbr[k];
            if (nd < dist[w] && nd <= maxDepth) {
                dist[w] = nd;
                heap.pushOrDecrease(w, nd);
            }
        }
    }
    out.resize(size_t(n));
    for (int v = 0; v < n; ++v) out[v] = float(dist[v]);
}

bool allPairsDepths(const SparseGraph& graph, double maxDepth, std::vector<float>& packed, AllPairsScratch& scratch,
                    const std::function<bool(size_t)>& sourceDone) {
    constexpr double inf = std::numeric_limits<double>::infinity();
    // A portal whose reaching depth exceeds its known depth by more than rounding is not on a
    // least path, so its row cannot lower anything (a looser test only costs a redundant row).
    constexpr double kPortalSlack = 1e-9;
    const size_t n = size_t(graph.vertexCount());
    std::vector<double>& rows = scratch.rows;
    rows.resize(n > 1 ? n * (n - 1) / 2 : 0);
    std::vector<double>& best = scratch.best;  // best[x], x > s: the least depth from s found so far
    best.assign(n, inf);
    std::vector<double>& reach = scratch.dijkstra.distance;  // the depth at which the search reached a vertex
    reach.assign(n, inf);
    scratch.dijkstra.slot.assign(n, -1);  // every pop resets its slot, so this holds from source to source
    std::vector<int32_t>& touched = scratch.touched;
    touched.clear();
    const int32_t* nbr = graph.neighbours().data();
    const float* dep = graph.depths().data();
    const auto known = [&](size_t v, size_t s) { return rows[packedPairIndex(n, v, s)]; };  // d(v, s), v < s
    for (size_t s = 0; s + 1 < n; ++s) {
        const size_t width = n - s - 1;  // targets s+1 … n-1
        double* row = best.data() + s + 1;
        std::fill(row, row + width, inf);
        IndexedHeap heap(scratch.dijkstra.heap, scratch.dijkstra.slot);
        reach[s] = 0;
        touched.push_back(int32_t(s));
        heap.pushOrDecrease(int32_t(s), 0.0);
        while (!heap.empty()) {
            const auto [d, u] = heap.pop();
            if (size_t(u) < s) {
                // A portal reached on a least path: d(s,u) + d(u,x) bounds every target, and is
                // exact for every x whose least path passes through u.
                const double via = known(size_t(u), s);
                const double* portal = rows.data() + packedPairIndex(n, size_t(u), s + 1);
                for (size_t x = 0; x < width; ++x) row[x] = std::min(row[x], via + portal[x]);
                continue;
            }
            if (size_t(u) > s) {
                // A portal got here first, so its row also covers everything beyond u.
                if (row[size_t(u) - s - 1] <= d) continue;
                row[size_t(u) - s - 1] = d;
            }
            for (int32_t k = graph.begin(u); k < graph.end(u); ++k) {
                const int32_t w = nbr[k];
                const double nd = d + double(dep[k]);
                if (!(nd < reach[w]) || nd > maxDepth) continue;
                if (size_t(w) < s ? nd > known(size_t(w), s) * (1 + kPortalSlack) : best[w] <= nd) continue;
                if (reach[w] == inf) touched.push_back(w);
                reach[w] = nd;
                heap.pushOrDecrease(w, nd);
            }
        }
        for (const int32_t v : touched) reach[v] = inf;
        touched.clear();
        double* out = rows.data() + packedPairIndex(n, s, s + 1);
        for (size_t x = 0; x < width; ++x) out[x] = row[x] <= maxDepth ? row[x] : inf;
        if (sourceDone && !sourceDone(s + 1)) return false;
    }
    packed.assign(rows.begin(), rows.end());
    return true;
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
