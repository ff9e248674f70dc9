// A 64-bit FNV-1a hash of plain values: what identifies the inputs of a cached result (the
// light caches on disk), not a cryptographic digest.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace lg {

class Hasher {
public:
    void bytes(const void* data, size_t size) {
        const auto* p = static_cast<const unsigned char*>(data);
        for (size_t i = 0; i < size; ++i) value_ = (value_ ^ p[i]) * 0x100000001b3ULL;
    }
    // Trivially copyable values only, and types without padding (the bytes are hashed).
    template <typename T>
    Hasher& add(const T& v) {
        static_assert(std::is_trivially_copyable<T>::value, "hash plain values");
        bytes(&v, sizeof v);
        return *this;
    }
    uint64_t value() const { return value_; }

private:
    uint64_t value_ = 0xcbf29ce484222325ULL;
};

}  // namespace lg
