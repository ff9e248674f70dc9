// All-pairs least-occluded paths of one real graph (a PLY from bench_multiple), in one run, each
// timed as the best of three:
//  - ours, as create-graph and the bake run it: the all-pairs solve (Dijkstra from every vertex,
//    reusing earlier rows) on density depth with the path cutoff, then one exp per pair
//    (grey extinction, as by default), written out as the full n x n RGB matrix;
//  - plain Dijkstra from every vertex, without and with the cutoff, for comparison;
//  - the original's algorithm (SPEC §3.6): max-product Floyd-Warshall on an n x n RGB matrix
//    of edge transmittances, per channel, skipping all-zero entries;
//  - our min-plus Floyd-Warshall on depth (the tests' oracle: one channel, vectorisable).
// Prints the times and the speed-ups. Usage: bench_paths GRAPH.ply
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "graph/shortest_paths.h"

namespace {

// Best of three runs of `work`, in seconds.
template <typename F>
double bestOfThree(F&& work) {
    double best = std::numeric_limits<double>::infinity();
    for (int run = 0; run < 3; ++run) {
        const auto t0 = std::chrono::steady_clock::now();
        work();
        best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    return best;
}

}  // namespace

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
    // create-graph's default path_cutoff (1e-6): paths below it carry no light, so searches stop there.
    const double cutoffDepth = -std::log(1e-6) / sigma[0];

    std::vector<float> packed, ours(n * n * 3);
    lg::AllPairsScratch pairScratch;
    const double solve = bestOfThree([&] { lg::allPairsDepths(graph, cutoffDepth, packed, pairScratch); });
    const double solveAndExp = bestOfThree([&] {
        lg::allPairsDepths(graph, cutoffDepth, packed, pairScratch);
        const float sigmaGrey = float(sigma[0]);
        for (size_t i = 0; i < n; ++i) {
            float* diagonal = &ours[(i * n + i) * 3];
            diagonal[0] = diagonal[1] = diagonal[2] = 1;
            for (size_t j = i + 1; j < n; ++j) {
                const float t = std::exp(-sigmaGrey * packed[lg::packedPairIndex(n, i, j)]);  // exp(-inf) = 0
                float* ij = &ours[(i * n + j) * 3];
                float* ji = &ours[(j * n + i) * 3];
                ij[0] = ij[1] = ij[2] = ji[0] = ji[1] = ji[2] = t;
            }
        }
    });
    size_t kept = 0;
    for (const float d : packed) kept += d != lg::kUnreachable;

    lg::DijkstraScratch scratch;
    std::vector<float> row;
    const double dijkstra = bestOfThree([&] {
        for (size_t s = 0; s < n; ++s) lg::shortestDepths(graph, int(s), row, scratch);
    });
    const double dijkstraCutoff = bestOfThree([&] {
        for (size_t s = 0; s < n; ++s) lg::shortestDepths(graph, int(s), row, scratch, cutoffDepth);
    });

    // The original: W_ij = edge transmittance, then W_ij = max(W_ij, W_ik W_kj) per channel.
    std::vector<double> w;
    const double original = bestOfThree([&] {
        w.assign(n * n * 3, 0.0);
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
    });
    std::vector<float> oracle;
    const double minPlus = bestOfThree([&] { oracle = lg::floydWarshall(graph); });

    // The two transmittance matrices agree, up to the cutoff (pairs below it are 0 in ours).
    double worst = 0;
    for (size_t k = 0; k < n * n * 3; ++k) worst = std::max(worst, std::fabs(double(ours[k]) - w[k]));
    std::printf("graph: %d vertices, %d edges; %.0f%% of the pairs above the path cutoff; largest transmittance "
                "difference from the original %.2g (oracle[0][n-1] %.3f)\n",
                vertices, edgeCount, 100.0 * double(kept) / double(packed.size()), worst, double(oracle[n - 1]));
    std::printf("ours: all-pairs solve + transmittances:  %.4f s  (solve alone %.4f s)\n", solveAndExp, solve);
    std::printf("plain Dijkstra from every vertex:        %.4f s  (%.4f s with the cutoff; %.1fx the solve)\n",
                dijkstra, dijkstraCutoff, dijkstraCutoff / solve);
    std::printf("original max-product RGB Floyd-Warshall: %.4f s  (%.1fx slower than ours, %.1fx slower than the "
                "solve alone)\n",
                original, original / solveAndExp, original / solve);
    std::printf("min-plus Floyd-Warshall (test oracle):   %.4f s  (%.1fx slower than the solve)\n", minPlus,
                minPlus / solve);
    return 0;
}
