#include "scene/camera.h"

#include <cmath>

#include "core/error.h"
#include "core/params.h"

namespace lg {

Camera::Camera(Vec3 eye, Mat3 toWorld, double tanHalfFovX)
    : eye_(eye), toWorld_(toWorld), tanHalfFovX_(tanHalfFovX) {}

Camera Camera::fromParams(const ParamReader& params) {
    const Vec3 eye = params.getFloat3("position");
    if (params.isSet("look_at") && params.isSet("rotation"))
        fail(Status::InvalidArgument, "camera: give either 'look_at' or 'rotation', not both");
    if (params.isSet("fov") && params.isSet("focal_length"))
        fail(Status::InvalidArgument, "camera: give either 'fov' or 'focal_length', not both");
    if (params.isSet("up") && !params.isSet("look_at"))
        fail(Status::InvalidArgument, "camera: 'up' is only used with 'look_at'");

    Mat3 toWorld;
    if (params.isSet("look_at")) {
        const Vec3 forward = params.getFloat3("look_at") - eye;
        if (!(length(forward) > 0))
            fail(Status::InvalidArgument, "camera: 'look_at' equals 'position'");
        const Vec3 f = normalize(forward);
        const Vec3 up = params.getFloat3("up");
        const Vec3 side = cross(f, up);
        if (!(length(side) > 1e-9 * length(up)) || !(length(up) > 0))
            fail(Status::InvalidArgument, "camera: 'up' is zero or parallel to the view direction");
        const Vec3 right = normalize(side);
        const Vec3 trueUp = cross(right, f);
        for (int i = 0; i < 3; ++i) {  // columns: right, up, backwards
            toWorld.m[i][0] = right[i];
            toWorld.m[i][1] = trueUp[i];
            toWorld.m[i][2] = -f[i];
        }
    } else {
        toWorld = rotationEuler(params.getFloat3("rotation"));
    }
    const double tanHalf = params.isSet("fov")
                               ? std::tan(radians(params.getFloat("fov")) / 2)
                               : params.getFloat("sensor_width") / (2 * params.getFloat("focal_length"));
    if (!(tanHalf > 0) || !std::isfinite(tanHalf))
        fail(Status::InvalidArgument, "camera: the field of view is degenerate");
    return Camera(eye, toWorld, tanHalf);
}

}  // namespace lg
