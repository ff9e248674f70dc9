// Dijkstra against the O(n^3) Floyd–Warshall oracle, on random graphs and on real graphs the
// library built (read from the PLY files test_multiple writes). Compiles the pure-C++ graph
// sources directly: white-box, below the C API.
#include <cmath>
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

void compareWithOracle(const lg::SparseGraph& g, const char* what) {
    const std::vector<float> oracle = lg::floydWarshall(g);
    const int n = g.vertexCount();
    lg::DijkstraScratch scratch;
    std::vector<float> row;
    for (int s = 0; s < n; ++s) {
        lg::shortestDepths(g, s, row, scratch);
        for (int t = 0; t < n; ++t) {
            const float want = oracle[size_t(s) * n + t], got = row[t];
            if (want == lg::kUnreachable || got == lg::kUnreachable) {
                if (want != got) fail_msg("%s: %d -> %d reachability differs", what, s, t);
                continue;
            }
            if (std::fabs(got - want) > 1e-6 * std::max(1.0f, want))
                fail_msg("%s: %d -> %d: Dijkstra %.9g, Floyd-Warshall %.9g", what, s, t, got, want);
        }
    }
}

void randomGraphs(void**) {
    std::mt19937 rng(1234);
    for (int trial = 0; trial < 20; ++trial) {
        const int n = 5 + trial * 7;
        std::vector<lg::GraphEdge> edges;
        std::uniform_real_distribution<float> depth(0.0f, 3.0f);
        std::uniform_int_distribution<int> vertex(0, n - 1);
        for (int e = 0; e < n * 3; ++e) {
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
    assert_int_equal(lg::connectedComponents(lg::SparseGraph(5, {{0, 1, 1}, {2, 3, 1}})), 3);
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
        cmocka_unit_test(realGraphs),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
