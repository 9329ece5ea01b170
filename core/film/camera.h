#pragma once
// Pinhole camera. Pixel (x, y) has x to the right and y down from the top-left corner.
#include "math/vec3.h"

namespace fenestra {

struct Camera {
    Vec3 position, look_at{0, 1, 0}, up{0, 0, 1};
    double fov_deg = 60;  // horizontal
    int width = 640, height = 480;

    Camera() = default;
    Camera(Vec3 position, Vec3 look_at, Vec3 up, double fov_deg, int width, int height);

    // World direction (unit) through continuous film coordinates (px, py) in [0,W)x[0,H).
    Vec3 direction(double px, double py) const;
    struct Projection {
        bool visible = false;
        int pixel = 0;
        double cos_axis = 0;  // cosine between the ray to the point and the optical axis
    };
    // direction_to_point must be unit.
    Projection project(Vec3 direction_to_point) const;
    // Area of one pixel on the image plane at unit distance.
    double pixel_area() const { return pixel_w_ * pixel_h_; }

  private:
    Vec3 forward_, right_, down_;
    double tan_x_ = 0, tan_y_ = 0;
    // Pixel size on the image plane at unit distance, and its inverse: per-ray mapping
    // between film and image plane multiplies instead of dividing.
    double pixel_w_ = 0, pixel_h_ = 0, inv_pixel_w_ = 0, inv_pixel_h_ = 0;
};

}  // namespace fenestra
