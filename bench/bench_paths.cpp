// All-pairs least-occluded paths of one real graph (a PLY from bench_multiple), in one run:
//  - ours: Dijkstra from every vertex on density depth, then RGB transmittances exp(-σ_t d);
//  - the original's algorithm (SPEC §3.6): max-product Floyd-Warshall on an n x n RGB matrix
//    of edge transmittances, per channel, skipping all-zero entries;
//  - our min-plus Floyd-Warshall on depth (the tests' oracle: one channel, vectorisable).
// Prints the times and the speed-ups. Usage: bench_paths GRAPH.ply
#include <algorithm>
#include <chrono>
#include <cmath>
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
    const size_t n = size_t(vertices);
    const double sigma[3] = {1.6, 1.6, 1.6};  // default extinction: absorption 0.1 + scattering 1.5
    using clock = std::chrono::steady_clock;

    // Ours: Dijkstra + transmittances for every pair and channel, as the bake computes them
    // (one float exp per pair when the extinction is grey, as here and by default).
    const auto t0 = clock::now();
    lg::DijkstraScratch scratch;
    std::vector<float> row;
    std::vector<float> ours(n * n * 3);
    const bool grey = sigma[0] == sigma[1] && sigma[1] == sigma[2];
    const float sigmaF[3] = {float(sigma[0]), float(sigma[1]), float(sigma[2])};
    for (size_t s = 0; s < n; ++s) {
        lg::shortestDepths(graph, int(s), row, scratch);
        float* out = &ours[s * n * 3];
        for (size_t t = 0; t < n; ++t) {
            if (grey) {
                out[3 * t] = out[3 * t + 1] = out[3 * t + 2] = std::exp(-sigmaF[0] * row[t]);
            } else {
                for (int c = 0; c < 3; ++c) out[3 * t + c] = std::exp(-sigmaF[c] * row[t]);
            }
        }
    }
    const auto t1 = clock::now();
    // Dijkstra alone, for the split of the time above.
    for (size_t s = 0; s < n; ++s) lg::shortestDepths(graph, int(s), row, scratch);
    const auto t1b = clock::now();
    // As create-graph runs it: paths whose transmittance falls below path_cutoff (1e-6) carry no
    // light, so the search stops at that depth (the same pairs above the cutoff, exactly).
    const double cutoffDepth = -std::log(1e-6) / sigma[0];
    size_t kept = 0;
    for (size_t s = 0; s < n; ++s) {
        lg::shortestDepths(graph, int(s), row, scratch, cutoffDepth);
        for (size_t t = 0; t < n; ++t) kept += row[t] != lg::kUnreachable;
    }
    const auto t1c = clock::now();

    // The original: W_ij = edge transmittance, then W_ij = max(W_ij, W_ik W_kj) per channel.
    std::vector<double> w(n * n * 3, 0.0);
    for (const auto& e : edges)
        for (int c = 0; c < 3; ++c)
            w[(size_t(e.a) * n + size_t(e.b)) * 3 + c] = w[(size_t(e.b) * n + size_t(e.a)) * 3 + c] =
                std::exp(-sigma[c] * double(e.depth));
    const auto nonzero = [&](size_t i, size_t j) {
        const double* v = &w[(i * n + j) * 3];
        return v[0] * v[0] + v[1] * v[1] + v[2] * v[2] > 0;
    };
    for (size_t k = 0; k < n; ++k)
        for (size_t i = 0; i < n; ++i) {
            if (!nonzero(i, k)) continue;
            for (size_t j = 0; j < n; ++j) {
                if (!nonzero(k, j)) continue;
                for (int c = 0; c < 3; ++c) {
                    double& ij = w[(i * n + j) * 3 + c];
                    ij = std::max(ij, w[(i * n + k) * 3 + c] * w[(k * n + j) * 3 + c]);
                }
            }
        }
    for (size_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) w[(i * n + i) * 3 + c] = 1;
    const auto t2 = clock::now();
    const std::vector<float> oracle = lg::floydWarshall(graph);
    const auto t3 = clock::now();

    double worst = 0;  // the two transmittance matrices agree
    for (size_t k = 0; k < n * n * 3; ++k) worst = std::max(worst, std::fabs(double(ours[k]) - w[k]));
    const double dijkstra = std::chrono::duration<double>(t1 - t0).count();
    const double original = std::chrono::duration<double>(t2 - t1c).count();
    const double withCutoff = std::chrono::duration<double>(t1c - t1b).count();
    const double minPlus = std::chrono::duration<double>(t3 - t2).count();
    std::printf("graph: %d vertices, %d edges; largest transmittance difference %.2g (oracle[0][n-1] %.3f)\n",
                vertices, edgeCount, worst, double(oracle[n - 1]));
    std::printf("Dijkstra + RGB transmittances:          %.4f s  (Dijkstra alone %.4f s)\n", dijkstra,
                std::chrono::duration<double>(t1b - t1).count());
    std::printf("Dijkstra with the path cutoff (as create-graph): %.4f s, %.0f%% of the pairs within it\n",
                withCutoff, 100.0 * double(kept) / double(n * n));
    std::printf("original max-product RGB Floyd-Warshall: %.4f s  (%.1fx slower than Dijkstra + transmittances, "
                "%.1fx slower than Dijkstra with the cutoff)\n",
                original, original / dijkstra, original / withCutoff);
    std::printf("min-plus Floyd-Warshall (test oracle):  %.4f s  (%.1fx slower than Dijkstra)\n", minPlus,
                minPlus / dijkstra);
    return 0;
}
