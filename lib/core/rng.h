// Counter-based random numbers: a stream is a pure function of its key (seed, pixel, sample,
// ...) and a counter, so results never depend on thread count, tile size or tile order.
// The mixer is SplitMix64's finaliser (Steele, Lea & Flood 2014), a full-avalanche bijection.
#pragma once

#include <cstdint>

namespace lg {

constexpr uint64_t mix64(uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

// Combines key words into one stream key; order matters.
constexpr uint64_t hashKey(uint64_t a, uint64_t b) { return mix64(a ^ mix64(b + 0x9e3779b97f4a7c15ULL)); }
constexpr uint64_t hashKey(uint64_t a, uint64_t b, uint64_t c) { return hashKey(hashKey(a, b), c); }

// A stream of uniform numbers for one key. Cheap to create; not shared between threads.
class RandomStream {
public:
    explicit constexpr RandomStream(uint64_t key) : key_(key) {}
    uint64_t nextBits() { return mix64(key_ + 0x9e3779b97f4a7c15ULL * ++counter_); }
    // Uniform in [0, 1): the top 24 bits, so the value is exact in float and never 1.
    float uniform() { return float(nextBits() >> 40) * 0x1.0p-24f; }

    // An independent stream for another use of the same key (e.g. shadow rays vs the camera
    // ray), so that what one use consumes never shifts the other's numbers.
    RandomStream split(uint64_t salt) const { return RandomStream(hashKey(key_, salt)); }

    // Uniform in [0, 1) with 53 bits, for picking among many items.
    double uniformDouble() { return double(nextBits() >> 11) * 0x1.0p-53; }

private:
    uint64_t key_;
    uint64_t counter_ = 0;
};

}  // namespace lg
