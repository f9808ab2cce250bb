// Pinhole camera: position, look-at point, up vector, vertical field of
// view and resolution. Pixel (x, y) is row y from the top; its ray goes through the pixel
// centre with a unit direction, so a hit's t is the distance from the eye (the Z AOV).
#pragma once

#include "golden/ray.h"
#include "scene/settings.h"

namespace rbsim {

class Camera {
 public:
  // Throws std::invalid_argument when look_at equals position or up is parallel to the
  // view direction (no frame can be built).
  explicit Camera(const CameraSettings& settings);

  // The primary ray through pixel (x, y), with its ray cone (ray.h): width 0 at the
  // pinhole, spread pixel_spread().
  Ray primary(int x, int y) const;
  // A pixel's footprint per unit distance along the view axis: 2·tan(fov/2) / height.
  double pixel_spread() const { return 2.0 * half_height_ / static_cast<double>(height_); }
  int width() const { return width_; }
  int height() const { return height_; }
  const Vec3& forward() const { return forward_; }
  const Vec3& right() const { return right_; }
  const Vec3& up() const { return up_; }

 private:
  Vec3 position_, forward_, right_, up_;
  double half_width_ = 0.0, half_height_ = 0.0;  // tan(fov/2) times the aspect, and tan
  int width_ = 0, height_ = 0;
};

}  // namespace rbsim
