// Linked into every fuzzer: operator new refuses single requests above 1 GiB with
// std::bad_alloc, as a production allocator refuses impossible ones. OpenVDB 10 allocates the
// compressed-block sizes a file claims before reading them; the library turns the bad_alloc
// into LG_ERROR_FORMAT, but ASan's own operator new would abort the run instead (and libFuzzer
// would report a claim of a few GB as an out-of-memory crash). Memory errors are still caught:
// these forward to malloc/free, which ASan instruments.
#include <cstddef>
#include <cstdlib>
#include <new>

namespace {
constexpr std::size_t kLargestRequest = std::size_t(1) << 30;

void* allocate(std::size_t size) {
    if (size > kLargestRequest) throw std::bad_alloc();
    if (void* p = std::malloc(size ? size : 1)) return p;
    throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t size) { return allocate(size); }
void* operator new[](std::size_t size) { return allocate(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
    return size > kLargestRequest ? nullptr : std::malloc(size ? size : 1);
}
void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept { return operator new(size, tag); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
