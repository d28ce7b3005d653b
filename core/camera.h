// Camera: orthographic or perspective, with a right/down/forward basis so that image
// columns follow `right` and image rows follow `down` (row 0 at the top).
//
// The default (front) view looks along +z with right = +x and down = +y: z = 0 is the
// face nearest the eye, columns follow +x and row 0 shows y = 0. At zoom 1 the window
// is sized so that the volume's x-y extent fills the image (for an image with the
// volume's aspect ratio it fits exactly; otherwise the larger ratio wins), and the same
// scale is used for every view direction, so turning the volume does not rescale it.
#pragma once

#include <glm/glm.hpp>

#include "core/box.h"
#include "core/ray.h"

namespace fluoray {

enum class Projection { Orthographic, Perspective };

// A view as the CLI states it: angles in degrees about the volume centre.
//   azimuth: turn about the vertical axis; +90 is the right view (eye at +x).
//   elevation: tilt; +90 is the top view (eye above, at −y, looking along +y).
//   roll: turn of the picture about the view direction.
struct ViewAngles {
    double azimuth = 0.0, elevation = 0.0, roll = 0.0;
};

// front, back, left, right, top, bottom. Returns false for an unknown name.
bool NamedView(const char *name, ViewAngles *angles);

struct Camera {
    // Camera Public Methods
    // Ray through continuous pixel position (px, py); the centre of pixel (i, j) is
    // (i + 0.5, j + 0.5). Direction is unit length.
    Ray GenerateRay(double px, double py) const;
    // Eye-space depth of a world point: distance along `forward` from the eye plane.
    // (Inline: the mesh raster's tiles ask it for every pixel with a hit.)
    float Depth(glm::vec3 p) const { return float(glm::dot(glm::dvec3(p) - position, forward)); }
    double HalfWidth() const { return halfHeight * double(width) / double(height); }

    // Camera Public Members
    Projection projection = Projection::Orthographic;
    int width = 1, height = 1;
    glm::dvec3 position{0.0};  // eye (perspective) or the centre of the image plane
    glm::dvec3 right{1, 0, 0}, down{0, 1, 0}, forward{0, 0, 1};
    // Orthographic: half the window height in world units.
    // Perspective: tan(half the vertical field of view).
    double halfHeight = 1.0;
};

struct CameraSettings {
    ViewAngles angles;
    double zoom = 1.0;
    Projection projection = Projection::Orthographic;
    double fovYDeg = 30.0;  // perspective only
};

// A camera orbiting the centre of `bounds` (world space) as described above.
Camera OrbitCamera(const Box &bounds, const CameraSettings &settings, int width, int height);

// Look-at form. `up` is the world direction that should appear upwards in the picture.
// Orthographic: `size` is the window height in world units; perspective: the vertical
// field of view in degrees.
Camera LookAtCamera(glm::dvec3 eye, glm::dvec3 target, glm::dvec3 up, Projection projection,
                    double size, int width, int height);

}  // namespace fluoray
