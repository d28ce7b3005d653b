#include "core/camera.h"

#include <cmath>
#include <cstring>

#include "core/math.h"

namespace fluoray {

bool NamedView(const char *name, ViewAngles *a) {
    struct Entry {
        const char *name;
        double az, el;
    };
    static const Entry views[] = {{"front", 0, 0},  {"back", 180, 0}, {"right", 90, 0},
                                  {"left", -90, 0}, {"top", 0, 90},   {"bottom", 0, -90}};
    for (const Entry &v : views)
        if (std::strcmp(name, v.name) == 0) {
            *a = ViewAngles{v.az, v.el, 0.0};
            return true;
        }
    return false;
}

Ray Camera::GenerateRay(double px, double py) const {
    // Screen position in [-1, 1] across the window, scaled to the window's half sizes.
    double sx = (2.0 * px / width - 1.0) * HalfWidth();
    double sy = (2.0 * py / height - 1.0) * halfHeight;
    Ray ray;
    if (projection == Projection::Orthographic) {
        ray.o = glm::vec3(position + right * sx + down * sy);
        ray.d = glm::vec3(forward);
    } else {
        ray.o = glm::vec3(position);
        ray.d = glm::vec3(glm::normalize(forward + right * sx + down * sy));
    }
    return ray;
}

namespace {
// Rotation of v about unit axis k by angle (radians), Rodrigues' formula.
glm::dvec3 Rotate(glm::dvec3 v, glm::dvec3 k, double angle) {
    double c = std::cos(angle), s = std::sin(angle);
    return v * c + glm::cross(k, v) * s + k * glm::dot(k, v) * (1.0 - c);
}
}  // namespace

Camera OrbitCamera(const Box &bounds, const CameraSettings &st, int width, int height) {
    Camera cam;
    cam.projection = st.projection;
    cam.width = width;
    cam.height = height;

    // Basis: start from the front view, tilt by elevation about the right axis, then
    // turn by azimuth about the world's vertical axis (up = −y), then roll.
    glm::dvec3 right(1, 0, 0), down(0, 1, 0), forward(0, 0, 1);
    const glm::dvec3 up(0, -1, 0);
    double el = Radians(st.angles.elevation), az = Radians(st.angles.azimuth);
    forward = Rotate(forward, right, -el);
    down = Rotate(down, right, -el);
    forward = Rotate(forward, up, az);
    down = Rotate(down, up, az);
    right = Rotate(right, up, az);
    double roll = Radians(st.angles.roll);
    right = Rotate(right, forward, roll);
    down = Rotate(down, forward, roll);
    cam.right = right, cam.down = down, cam.forward = forward;

    // Window: the volume's x-y extent fills the picture at zoom 1.
    glm::dvec3 extent = glm::dvec3(bounds.Size());
    glm::dvec3 centre = glm::dvec3(bounds.Centre());
    double aspect = double(width) / double(height);
    double halfH = 0.5 * std::max(extent.y, extent.x / aspect);
    double zoom = st.zoom > 0.0 ? st.zoom : 1.0;
    double radius = 0.5 * glm::length(extent);

    if (st.projection == Projection::Orthographic) {
        cam.halfHeight = halfH / zoom;
        // Image plane just outside the bounding sphere, so depths are positive.
        cam.position = centre - forward * (radius * 1.01 + 1e-3);
    } else {
        // The eye sits where the centre plane is framed like the orthographic view at
        // zoom 1; zoom then narrows the field of view without moving the eye.
        double tanHalf = std::tan(Radians(st.fovYDeg) * 0.5);
        double distance = halfH / tanHalf;
        cam.halfHeight = tanHalf / zoom;
        cam.position = centre - forward * distance;
    }
    return cam;
}

Camera LookAtCamera(glm::dvec3 eye, glm::dvec3 target, glm::dvec3 up, Projection projection,
                    double size, int width, int height) {
    Camera cam;
    cam.projection = projection;
    cam.width = width;
    cam.height = height;
    cam.position = eye;
    cam.forward = glm::normalize(target - eye);
    cam.right = glm::normalize(glm::cross(cam.forward, up));
    // right × down = forward  ⇒  down = forward × right.
    cam.down = glm::cross(cam.forward, cam.right);
    if (projection == Projection::Orthographic)
        cam.halfHeight = 0.5 * size;
    else
        cam.halfHeight = std::tan(Radians(size) * 0.5);
    return cam;
}

}  // namespace fluoray
