// Dijkstra per source and the all-pairs solve create-graph runs (Dijkstra reusing earlier rows)
// against the O(n^3) Floyd–Warshall oracle, on random graphs and on real graphs the library
// built (read from the PLY files test_multiple writes). Compiles the pure-C++ graph
// sources directly: white-box, below the C API.
#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

extern "C" {
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>

#include <cmocka.h>
}

#include "graph/shortest_paths.h"

namespace {

bool sameDepth(float want, float got) {
    if (want == lg::kUnreachable || got == lg::kUnreachable) return want == got;
    return std::fabs(got - want) <= 1e-6 * std::max(1.0f, want);
}

void compareWithOracle(const lg::SparseGraph& g, const char* what) {
    const std::vector<float> oracle = lg::floydWarshall(g);
    const size_t n = size_t(g.vertexCount());
    lg::DijkstraScratch scratch;
    std::vector<float> row;
    for (size_t s = 0; s < n; ++s) {
        lg::shortestDepths(g, int(s), row, scratch);
        for (size_t t = 0; t < n; ++t)
            if (!sameDepth(oracle[s * n + t], row[t]))
                fail_msg("%s: %zu -> %zu: Dijkstra %.9g, Floyd-Warshall %.9g", what, s, t, row[t], oracle[s * n + t]);
    }
    lg::AllPairsScratch pairScratch;
    std::vector<float> packed;
    size_t reported = 0;
    assert_true(lg::allPairsDepths(g, std::numeric_limits<double>::infinity(), packed, pairScratch,
                                   [&](size_t sources) { return sources == ++reported; }));
    assert_int_equal(reported, n > 1 ? n - 1 : 0);
    assert_int_equal(packed.size(), n * (n - 1) / 2);
    for (size_t s = 0; s < n; ++s)
        for (size_t t = s + 1; t < n; ++t) {
            const float got = packed[lg::packedPairIndex(n, s, t)];
            if (!sameDepth(oracle[s * n + t], got))
                fail_msg("%s: %zu -> %zu: all-pairs %.9g, Floyd-Warshall %.9g", what, s, t, got, oracle[s * n + t]);
        }
}

void randomGraphs(void**) {
    std::mt19937 rng(1234);
    for (int trial = 0; trial < 20; ++trial) {
        const int n = 5 + trial * 7;
        std::vector<lg::GraphEdge> edges;
        std::uniform_real_distribution<float> depth(0.0f, 3.0f);
        std::uniform_int_distribution<int> vertex(0, n - 1);
        for (int e = 0; e < n * (trial % 3 + 1); ++e) {  // sparse ones fall apart into components
            int a = vertex(rng), b = vertex(rng);
            if (a == b) continue;
            if (a > b) std::swap(a, b);
            edges.push_back({a, b, trial % 5 == 0 ? 0.0f : depth(rng)});  // some zero-depth graphs
        }
        compareWithOracle(lg::SparseGraph(n, edges), "random graph");
    }
}

void pathsRespectTheirDepthLimit(void**) {
    // A chain 0-1-2-3 with depth 1 per edge: with a limit of 2.5, vertex 3 is out of reach.
    const lg::SparseGraph g(4, {{0, 1, 1.0f}, {1, 2, 1.0f}, {2, 3, 1.0f}});
    lg::DijkstraScratch scratch;
    std::vector<float> row;
    lg::shortestDepths(g, 0, row, scratch, 2.5);
    assert_true(row[0] == 0 && row[1] == 1 && row[2] == 2 && row[3] == lg::kUnreachable);
    lg::AllPairsScratch pairScratch;
    std::vector<float> packed;
    assert_true(lg::allPairsDepths(g, 2.5, packed, pairScratch));
    const float want[] = {1, 2, lg::kUnreachable, 1, 2, 1};  // 01 02 03 12 13 23
    for (size_t k = 0; k < 6; ++k) assert_true(packed[k] == want[k]);
    assert_int_equal(lg::connectedComponents(lg::SparseGraph(5, {{0, 1, 1}, {2, 3, 1}})), 3);
}

// With a depth limit, the all-pairs solve keeps exactly the pairs Dijkstra keeps, at the same
// depths: rows reused across sources carry the limit correctly.
void allPairsMatchDijkstraUnderALimit(void**) {
    std::mt19937 rng(99);
    std::uniform_real_distribution<float> depth(0.0f, 1.0f);
    const int n = 300;
    std::vector<lg::GraphEdge> edges;
    for (int a = 0; a < n; ++a)
        for (int step : {1, 2, 7, 31})
            if (a + step < n) edges.push_back({a, a + step, depth(rng)});
    const lg::SparseGraph g(n, edges);
    for (const double limit : {0.5, 2.0, 6.0}) {
        lg::AllPairsScratch pairScratch;
        std::vector<float> packed, row;
        assert_true(lg::allPairsDepths(g, limit, packed, pairScratch));
        lg::DijkstraScratch scratch;
        for (int s = 0; s < n; ++s) {
            lg::shortestDepths(g, s, row, scratch, limit);
            for (int t = s + 1; t < n; ++t) {
                const float got = packed[lg::packedPairIndex(size_t(n), size_t(s), size_t(t))];
                if (!sameDepth(row[size_t(t)], got))
                    fail_msg("limit %g: %d -> %d: all-pairs %.9g, Dijkstra %.9g", limit, s, t, got, row[size_t(t)]);
            }
        }
    }
}

void allPairsStopWhenAsked(void**) {
    const lg::SparseGraph g(50, {{0, 1, 1.0f}, {1, 2, 1.0f}});
    lg::AllPairsScratch pairScratch;
    std::vector<float> packed;
    size_t calls = 0;
    assert_false(lg::allPairsDepths(g, 10.0, packed, pairScratch, [&](size_t sources) {
        ++calls;
        return sources < 5;
    }));
    assert_int_equal(calls, 5);
}

// Reads vertices and edges of a PLY written by lg_graph_write_ply.
bool readPly(const std::string& path, int& n, std::vector<lg::GraphEdge>& edges) {
    std::ifstream in(path);
    if (!in) return false;
    std::string line;
    int vertexCount = -1, edgeCount = -1;
    while (std::getline(in, line) && line != "end_header") {
        std::istringstream words(line);
        std::string a, b;
        int count;
        if (words >> a >> b >> count && a == "element") (b == "vertex" ? vertexCount : edgeCount) = count;
    }
    for (int v = 0; v < vertexCount; ++v) std::getline(in, line);
    for (int e = 0; e < edgeCount; ++e) {
        lg::GraphEdge edge{};
        in >> edge.a >> edge.b >> edge.depth;
        edges.push_back(edge);
    }
    n = vertexCount;
    return bool(in) && vertexCount > 0;
}

void realGraphs(void**) {
    const char* dir = std::getenv("LG_TEST_TMP");
    const std::string path = std::string(dir ? dir : "/tmp") + "/cloud_graph.ply";
    int n = 0;
    std::vector<lg::GraphEdge> edges;
    if (!readPly(path, n, edges)) fail_msg("cannot read %s (written by test_multiple)", path.c_str());
    assert_true(n > 500 && edges.size() > size_t(n));
    compareWithOracle(lg::SparseGraph(n, edges), "graph of the procedural cloud");
}

}  // namespace

int main() {
    const CMUnitTest tests[] = {
        cmocka_unit_test(randomGraphs),
        cmocka_unit_test(pathsRespectTheirDepthLimit),
        cmocka_unit_test(allPairsMatchDijkstraUnderALimit),
        cmocka_unit_test(allPairsStopWhenAsked),
        cmocka_unit_test(realGraphs),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
