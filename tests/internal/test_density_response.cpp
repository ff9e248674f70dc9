// The calibration's density response (msg/calibration.h): piecewise linear in ln ρ between its
// knots, constant beyond them, 1 when empty; what the MSG lookups multiply by.
#include <cmath>

extern "C" {
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>

#include <cmocka.h>
}

#include "msg/calibration.h"

namespace {

void empty_response_is_one(void**) {
    const lg::DensityResponse r;
    assert_true(r.empty());
    assert_true(r(0.0f) == 1.0f && r(1e-20f) == 1.0f && r(5.0f) == 1.0f && r(1e20f) == 1.0f);
}

void response_interpolates_in_log_density_and_clamps(void**) {
    lg::DensityResponse r;
    r.logDensity = {std::log(0.1f), std::log(1.0f), std::log(10.0f)};
    r.factor = {0.5f, 1.0f, 2.0f};
    assert_true(std::fabs(r(0.1f) - 0.5f) < 1e-6f);
    assert_true(std::fabs(r(1.0f) - 1.0f) < 1e-6f);
    assert_true(std::fabs(r(10.0f) - 2.0f) < 1e-6f);
    assert_true(std::fabs(r(std::sqrt(10.0f)) - 1.5f) < 1e-5f);   // halfway in ln ρ
    assert_true(std::fabs(r(std::sqrt(0.1f)) - 0.75f) < 1e-5f);
    assert_true(r(1e-6f) == 0.5f && r(0.0f) == 0.5f);            // constant below, ρ = 0 included
    assert_true(r(1e6f) == 2.0f);                                // and above
    // Monotone knots give a monotone response.
    float previous = 0;
    for (float rho = 0.01f; rho < 100.0f; rho *= 1.1f) {
        assert_true(r(rho) >= previous);
        previous = r(rho);
    }
}

// The mask clamp(max(ρ, floor), 0, 1)^p holds at the response's first knot below it, so that
// mask × response is constant in the faint fringe instead of falling as ρ^p; no response: ρ^p.
void mask_holds_at_the_first_knot(void**) {
    lg::DensityResponse r;
    r.logDensity = {std::log(0.25f), std::log(4.0f)};
    r.factor = {0.5f, 1.5f};
    const float floor = lg::maskFloor(r);
    assert_true(std::fabs(floor - 0.25f) < 1e-6f);
    assert_true(lg::maskFloor(lg::DensityResponse()) == 0.0f);
    for (float rho : {0.0f, 1e-6f, 0.01f, 0.2f})
        assert_true(std::fabs(lg::densityMask(rho, 1.0f, floor, 1.0f) * r(rho) - 0.25f * 0.5f) < 1e-6f);
    assert_true(std::fabs(lg::densityMask(0.5f, 2.0f, floor, 1.0f) - 0.25f) < 1e-6f);  // above the floor: ρ^p
    assert_true(lg::densityMask(7.0f, 1.0f, floor, 1.0f) == 1.0f);                   // clamped at 1
    assert_true(std::fabs(lg::densityMask(0.01f, 1.0f, 0.0f, 1.0f) - 0.01f) < 1e-7f);  // no response: no floor
    assert_true(lg::densityMask(0.01f, 0.0f, floor, 1.0f) == 1.0f);                  // power 0: no mask
    assert_true(std::fabs(lg::densityMask(0.5f, 1.0f, 0.0f, 4.0f) - 0.125f) < 1e-7f);  // saturating at density 4
    assert_true(lg::densityMask(5.0f, 1.0f, 0.0f, 4.0f) == 1.0f);
}

}  // namespace

int main() {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(empty_response_is_one),
        cmocka_unit_test(response_interpolates_in_log_density_and_clamps),
        cmocka_unit_test(mask_holds_at_the_first_knot),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
