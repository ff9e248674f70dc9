// The public header compiles as C++17 (built with -std=c++17 -pedantic -Werror) and its
// fixed-width types have the sizes the ABI promises.
#include "lightgraph.h"

#include <type_traits>

static_assert(sizeof(lg_status) == 4, "lg_status is 32 bits");
static_assert(sizeof(lg_aov_buffer) == 32, "lg_aov_buffer layout is part of the ABI");
static_assert(std::is_standard_layout<lg_aov_buffer>::value, "C layout");

int lgHeaderCheckCxx17() { return LG_VERSION_NUMBER; }
