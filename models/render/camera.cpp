#include "render/camera.h"

#include <cmath>
#include <stdexcept>

#include <glm/geometric.hpp>

namespace rbsim {

Camera::Camera(const CameraSettings& s) : position_(s.position), width_(s.width), height_(s.height) {
  const Vec3 view = s.look_at - s.position;
  if (glm::length(view) == 0.0) {
    throw std::invalid_argument("camera.look_at equals camera.position");
  }
  forward_ = glm::normalize(view);
  const Vec3 side = glm::cross(forward_, s.up);
  // Relative test: |f x up| = |up| sin(angle); below ~1e-9 rad the frame is meaningless.
  if (!(glm::length(side) > 1e-9 * glm::length(s.up))) {
    throw std::invalid_argument("camera.up is parallel to the view direction");
  }
  right_ = glm::normalize(side);
  up_ = glm::cross(right_, forward_);
  const double pi = 3.14159265358979323846;
  half_height_ = std::tan(0.5 * s.fov_degrees * pi / 180.0);
  half_width_ = half_height_ * static_cast<double>(width_) / static_cast<double>(height_);
}

Ray Camera::primary(int x, int y) const {
  const double sx = (2.0 * (x + 0.5) / width_ - 1.0) * half_width_;
  const double sy = (1.0 - 2.0 * (y + 0.5) / height_) * half_height_;
  Ray ray;
  ray.origin = position_;
  ray.direction = glm::normalize(forward_ + sx * right_ + sy * up_);
  ray.cone_spread = pixel_spread();
  return ray;
}

}  // namespace rbsim
