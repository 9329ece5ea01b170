#include "film/camera.h"

#include <stdexcept>
#include <string>

namespace fenestra {
namespace {

constexpr double kMaxPixels = 1e8;

}  // namespace

Camera::Camera(Vec3 position_, Vec3 look_at_, Vec3 up_, double fov, int w, int h)
    : position(position_), look_at(look_at_), up(up_), fov_deg(fov), width(w), height(h) {
    if (w <= 0 || h <= 0)
        throw std::invalid_argument("camera film must have positive size, got " +
                                    std::to_string(w) + " x " + std::to_string(h));
    if (static_cast<double>(w) * h > kMaxPixels)
        throw std::invalid_argument("camera film of " + std::to_string(w) + " x " +
                                    std::to_string(h) +
                                    " pixels is too large (at most 1e8 pixels)");
    if (!is_finite(position) || !is_finite(look_at) || !is_finite(up))
        throw std::invalid_argument("camera position, look_at and up must be finite");
    if (!(fov > 0 && fov < 180))
        throw std::invalid_argument("camera fov must be in (0, 180) degrees");
    Vec3 f = look_at - position;
    if (length(f) == 0) throw std::invalid_argument("camera look_at equals its position");
    if (length(up) == 0) throw std::invalid_argument("camera up must not be (0, 0, 0)");
    forward_ = normalize(f);
    Vec3 r = cross(forward_, up);
    if (length(r) < 1e-9 * length(up))  // relative: a tiny up is as good as any
        throw std::invalid_argument("camera up is parallel to the view direction");
    right_ = normalize(r);
    down_ = cross(forward_, right_);
    tan_x_ = std::tan(radians(fov) / 2);
    tan_y_ = tan_x_ * h / w;
    pixel_w_ = 2 * tan_x_ / w;
    pixel_h_ = 2 * tan_y_ / h;
    inv_pixel_w_ = 1 / pixel_w_;
    inv_pixel_h_ = 1 / pixel_h_;
}

Vec3 Camera::direction(double px, double py) const {
    const double sx = px * pixel_w_ - tan_x_, sy = py * pixel_h_ - tan_y_;
    return normalize(forward_ + right_ * sx + down_ * sy);
}

Camera::Projection Camera::project(Vec3 d) const {
    Projection p;
    const double z = dot(d, forward_);
    if (z <= 0) return p;
    const double inv_z = 1 / z;
    const double px = (dot(d, right_) * inv_z + tan_x_) * inv_pixel_w_;
    const double py = (dot(d, down_) * inv_z + tan_y_) * inv_pixel_h_;
    if (!(px >= 0 && px < width && py >= 0 && py < height)) return p;
    p.visible = true;
    p.pixel = static_cast<int>(py) * width + static_cast<int>(px);
    p.cos_axis = z;
    return p;
}

}  // namespace fenestra
