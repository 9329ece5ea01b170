#pragma once
// Daylight origins uniform over the silhouette of the scene's bounding box, seen from the
// source: every line through it meets the box, where `uniform`'s disk around the bounding
// sphere also sends lines past it (on `house`, 61% of them). `adaptive` draws its defensive
// share so. The faces of the box turned toward the source tile its silhouette, so a point
// uniform on one of them, chosen by projected area, is uniform on the silhouette.
#include "math/vec3.h"

namespace fenestra {

class BoxSilhouette {
  public:
    // The box from lo to hi, grown by a margin so that its faces lie outside every surface.
    BoxSilhouette(Vec3 lo, Vec3 hi, double margin);
    // Area of the silhouette seen along direction `toward_source` (unit): Σ |v_i| A_i.
    double area(Vec3 toward_source) const;
    // A point uniform on the silhouette, on the face it lies on, from three uniform numbers.
    Vec3 sample(Vec3 toward_source, double u0, double u1, double u2) const;
    // Whether the line through `point` along `toward_source` meets the box (a hair's breadth
    // grown, so that every line sample() draws does despite rounding).
    bool meets(Vec3 point, Vec3 toward_source) const;

  private:
    Vec3 lo_, hi_;
    double face_area_[3];  // of the faces across axis x, y and z
    double slack_;
};

}  // namespace fenestra
