#pragma once
// Small value types for geometry and colour.
#include <algorithm>
#include <cmath>

namespace fenestra {

struct Vec3 {
    double x = 0, y = 0, z = 0;
    constexpr Vec3() = default;
    constexpr Vec3(double x_, double y_, double z_) : x(x_), y(y_), z(z_) {}
    double operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
};

inline Vec3 operator+(Vec3 a, Vec3 b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
inline Vec3 operator-(Vec3 a, Vec3 b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
inline Vec3 operator-(Vec3 a) {
    return {-a.x, -a.y, -a.z};
}
inline Vec3 operator*(Vec3 a, double s) {
    return {a.x * s, a.y * s, a.z * s};
}
inline Vec3 operator*(double s, Vec3 a) {
    return a * s;
}
inline Vec3 operator/(Vec3 a, double s) {
    return a * (1.0 / s);
}
inline Vec3& operator+=(Vec3& a, Vec3 b) {
    return a = a + b;
}
inline double dot(Vec3 a, Vec3 b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline Vec3 cross(Vec3 a, Vec3 b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double length(Vec3 a) {
    return std::sqrt(dot(a, a));
}
inline Vec3 normalize(Vec3 a) {
    return a / length(a);
}
// Componentwise, for boxes.
inline Vec3 min(Vec3 a, Vec3 b) {
    return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)};
}
inline Vec3 max(Vec3 a, Vec3 b) {
    return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)};
}
inline bool is_finite(Vec3 a) {
    return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z);
}

// Linear Rec.709 RGB; photometric quantities are carried per channel.
struct Rgb {
    double r = 0, g = 0, b = 0;
    constexpr Rgb() = default;
    constexpr Rgb(double r_, double g_, double b_) : r(r_), g(g_), b(b_) {}
    constexpr explicit Rgb(double v) : r(v), g(v), b(v) {}
    // Photometric Y, the number every test and benchmark reads.
    double luminance() const { return 0.2126 * r + 0.7152 * g + 0.0722 * b; }
    double max() const { return std::max(r, std::max(g, b)); }
    bool is_black() const { return r == 0 && g == 0 && b == 0; }
};

inline Rgb operator+(Rgb a, Rgb b) {
    return {a.r + b.r, a.g + b.g, a.b + b.b};
}
inline Rgb operator*(Rgb a, Rgb b) {
    return {a.r * b.r, a.g * b.g, a.b * b.b};
}
inline Rgb operator*(Rgb a, double s) {
    return {a.r * s, a.g * s, a.b * s};
}
inline Rgb operator*(double s, Rgb a) {
    return a * s;
}
inline Rgb operator/(Rgb a, double s) {
    return a * (1.0 / s);
}
inline Rgb& operator+=(Rgb& a, Rgb b) {
    return a = a + b;
}
inline Rgb& operator*=(Rgb& a, Rgb b) {
    return a = a * b;
}
inline Rgb& operator*=(Rgb& a, double s) {
    return a = a * s;
}

constexpr double kPi = 3.14159265358979323846;
inline double radians(double deg) {
    return deg * kPi / 180.0;
}
inline double degrees(double rad) {
    return rad * 180.0 / kPi;
}

}  // namespace fenestra
