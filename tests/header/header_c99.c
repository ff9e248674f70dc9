/* The public header compiles as strict C99 (built with -std=c99 -pedantic -Werror). */
#include "lightgraph.h"

int lg_header_check_c99(void);
int lg_header_check_c99(void) {
    lg_aov_buffer buffer = {LG_AOV_BEAUTY, 0, 0, 4, 4};
    return (int)sizeof buffer + (int)LG_VERSION_NUMBER;
}
