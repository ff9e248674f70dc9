#include "core/math.h"

namespace lg {

Mat3 rotationX(double degrees) {
    const double c = std::cos(radians(degrees)), s = std::sin(radians(degrees));
    Mat3 r;
    r.m[1][1] = c; r.m[1][2] = -s;
    r.m[2][1] = s; r.m[2][2] = c;
    return r;
}

Mat3 rotationY(double degrees) {
    const double c = std::cos(radians(degrees)), s = std::sin(radians(degrees));
    Mat3 r;
    r.m[0][0] = c; r.m[0][2] = s;
    r.m[2][0] = -s; r.m[2][2] = c;
    return r;
}

Mat3 rotationZ(double degrees) {
    const double c = std::cos(radians(degrees)), s = std::sin(radians(degrees));
    Mat3 r;
    r.m[0][0] = c; r.m[0][1] = -s;
    r.m[1][0] = s; r.m[1][1] = c;
    return r;
}

Mat3 rotationEuler(Vec3 degrees) {
    return rotationZ(degrees.z) * rotationY(degrees.y) * rotationX(degrees.x);
}

}  // namespace lg
