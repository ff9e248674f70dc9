// All-pairs least-occluded paths of one real graph (a PLY from bench_multiple): Dijkstra from
// every vertex against the original's O(n^3) Floyd-Warshall, in the same run. Prints both
// times and the speed-up. Usage: bench_paths GRAPH.ply
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "graph/shortest_paths.h"

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: bench_paths GRAPH.ply\n");
        return 2;
    }
    std::ifstream in(argv[1]);
    std::string line;
    int vertices = -1, edgeCount = -1;
    while (std::getline(in, line) && line != "end_header") {
        std::istringstream words(line);
        std::string a, b;
        int count;
        if (words >> a >> b >> count && a == "element") (b == "vertex" ? vertices : edgeCount) = count;
    }
    for (int v = 0; v < vertices; ++v) std::getline(in, line);
    std::vector<lg::GraphEdge> edges(size_t(edgeCount > 0 ? edgeCount : 0));
    for (auto& e : edges) in >> e.a >> e.b >> e.depth;
    if (!in || vertices <= 0) {
        std::fprintf(stderr, "cannot read %s\n", argv[1]);
        return 1;
    }
    const lg::SparseGraph graph(vertices, edges);
    using clock = std::chrono::steady_clock;
    const auto t0 = clock::now();
    lg::DijkstraScratch scratch;
    std::vector<float> row;
    double checksum = 0;
    for (int s = 0; s < vertices; ++s) {
        lg::shortestDepths(graph, s, row, scratch);
        checksum += row[size_t(vertices - 1 - s)];
    }
    const auto t1 = clock::now();
    const std::vector<float> all = lg::floydWarshall(graph);
    const auto t2 = clock::now();
    const double dijkstra = std::chrono::duration<double>(t1 - t0).count();
    const double floyd = std::chrono::duration<double>(t2 - t1).count();
    std::printf("graph: %d vertices, %d edges (checksum %.3f / %.3f)\n", vertices, edgeCount, checksum,
                double(all[size_t(vertices) - 1]));
    std::printf("all-pairs Dijkstra: %.4f s\nFloyd-Warshall:     %.4f s\nspeed-up:           %.1fx\n", dijkstra, floyd,
                floyd / dijkstra);
    return 0;
}
