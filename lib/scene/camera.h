// Perspective pinhole camera looking down its local -Z axis with +Y up. Immutable.
#pragma once

#include "core/math.h"

namespace lg {

class ParamReader;

class Camera {
public:
    // Reads and validates every "camera" parameter.
    static Camera fromParams(const ParamReader& params);
    Camera(Vec3 eye, Mat3 toWorld, double tanHalfFovX);

    Vec3 eye() const { return eye_; }
    // Unit world direction through film position (fx, fy) of a width x height image, in pixel
    // units with (0, 0) the top-left corner.
    Vec3 direction(double fx, double fy, int width, int height) const {
        const double ax = tanHalfFovX_, ay = tanHalfFovX_ * height / width;
        const Vec3 local((2 * fx / width - 1) * ax, (1 - 2 * fy / height) * ay, -1);
        return normalize(toWorld_ * local);
    }

private:
    Vec3 eye_;
    Mat3 toWorld_;
    double tanHalfFovX_;
};

}  // namespace lg
