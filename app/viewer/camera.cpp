#include "camera.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>

namespace bmd::viewer {

glm::dvec3 Camera::eye() const { return target + rotation * glm::dvec3(0, 0, distance); }
glm::dvec3 Camera::up() const { return rotation * glm::dvec3(0, 1, 0); }
glm::dvec3 Camera::right() const { return rotation * glm::dvec3(1, 0, 0); }
glm::dvec3 Camera::forward() const { return rotation * glm::dvec3(0, 0, -1); }

glm::mat4 Camera::view() const { return glm::mat4(glm::lookAt(eye(), target, up())); }

glm::mat4 Camera::projection(float aspect) const {
  // Clip planes hug the scene so depth precision stays good at any zoom.
  double d = glm::length(eye() - scene_center);
  double r = std::max(scene_radius, 1e-9);
  double near_plane = std::max(d - 1.5 * r, 1e-3 * (d + r));
  double far_plane = d + 1.5 * r;
  return glm::mat4(glm::perspective(glm::radians(fov_y_deg), double(aspect), near_plane, far_plane));
}

glm::mat4 Camera::projection_containing(float aspect, float shown_aspect) const {
  if (!(shown_aspect > 0) || aspect >= shown_aspect) return projection(aspect);
  Camera c = *this;
  double t = std::tan(glm::radians(fov_y_deg) / 2) * double(shown_aspect) / double(aspect);
  c.fov_y_deg = glm::degrees(2 * std::atan(t));
  return c.projection(aspect);
}

void Camera::fit(const glm::dvec3& centre, double radius, float aspect) {
  target = centre;
  scene_center = centre;
  scene_radius = std::max(radius, 1e-9);
  double half_y = glm::radians(fov_y_deg) / 2;
  double half_x = std::atan(std::tan(half_y) * aspect);
  double half = std::min(half_x, half_y);
  distance = scene_radius / std::sin(half) * 1.05;
}

void Camera::fit_box(const glm::dvec3& lo, const glm::dvec3& hi, float aspect) {
  glm::dvec3 c = (lo + hi) * 0.5;
  fit(c, glm::length(hi - lo) * 0.5, aspect);  // clip planes from the sphere
  double ty = std::tan(glm::radians(fov_y_deg) / 2), tx = ty * aspect;
  glm::dvec3 r = right(), u = up(), b = -forward();
  double d = 0;
  for (int i = 0; i < 8; ++i) {
    glm::dvec3 p((i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z);
    glm::dvec3 rel = p - c;
    double z = glm::dot(rel, b);
    d = std::max({d, z + std::abs(glm::dot(rel, r)) / tx, z + std::abs(glm::dot(rel, u)) / ty});
  }
  if (d > 0) distance = d * 1.08;  // a little margin around the silhouette
}

// Bell's trackball: a sphere near the centre blending into a hyperbolic sheet,
// so dragging at the border rolls smoothly instead of jumping.
static glm::dvec3 trackball_point(glm::vec2 p, const Rect& vp) {
  double s = std::min(vp.w, vp.h) * 0.5;
  double x = (p.x - (vp.x + vp.w * 0.5)) / s;
  double y = -(p.y - (vp.y + vp.h * 0.5)) / s;
  double d2 = x * x + y * y;
  const double r2 = 1.0;
  double z = d2 <= r2 / 2 ? std::sqrt(r2 - d2) : (r2 / 2) / std::sqrt(d2);
  return glm::normalize(glm::dvec3(x, y, z));
}

void Camera::rotate(glm::vec2 from, glm::vec2 to, const Rect& viewport) {
  if (from == to) return;
  glm::dvec3 a = trackball_point(from, viewport);
  glm::dvec3 b = trackball_point(to, viewport);
  glm::dvec3 axis = glm::cross(a, b);
  double len = glm::length(axis);
  if (len < 1e-12) return;
  double angle = std::atan2(len, glm::dot(a, b)) * 1.6;  // a little faster than 1:1 feels natural
  // The object turns by (axis, angle) in camera space, so the camera turns the other way.
  glm::dquat q = glm::angleAxis(-angle, axis / len);
  rotation = glm::normalize(rotation * q);
}

void Camera::pan(glm::vec2 delta, const Rect& viewport) {
  double world_per_px = 2 * distance * std::tan(glm::radians(fov_y_deg) / 2) / std::max(viewport.h, 1.f);
  target += (-double(delta.x) * right() + double(delta.y) * up()) * world_per_px;
}

void Camera::zoom_toward(const glm::dvec3& anchor, double factor) {
  // A homothety about the anchor keeps the anchor's image fixed on the screen.
  target = anchor + (target - anchor) * factor;
  distance *= factor;
}

void Camera::set_center(const glm::dvec3& p) {
  glm::dvec3 e = eye();
  target = p;
  distance = std::max(glm::length(e - p), 1e-9);
  // Aim at the new centre from the same eye, keeping "up" as close as possible.
  glm::dvec3 back = glm::normalize(e - p);
  glm::dvec3 r = glm::cross(up(), back);
  if (glm::length(r) < 1e-9) r = right();
  r = glm::normalize(r);
  glm::dvec3 u = glm::cross(back, r);
  rotation = glm::normalize(glm::quat_cast(glm::dmat3(r, u, back)));
}

Ray Camera::ray(glm::vec2 cursor, const Rect& vp) const {
  double nx = 2.0 * (cursor.x - vp.x) / vp.w - 1.0;
  double ny = 1.0 - 2.0 * (cursor.y - vp.y) / vp.h;
  double t = std::tan(glm::radians(fov_y_deg) / 2);
  glm::dvec3 d = forward() + right() * (nx * t * vp.aspect()) + up() * (ny * t);
  return {eye(), glm::normalize(d)};
}

glm::dvec3 Camera::on_view_plane(glm::vec2 cursor, const Rect& vp, const glm::dvec3& p) const {
  Ray r = ray(cursor, vp);
  glm::dvec3 n = forward();
  double denom = glm::dot(r.dir, n);
  if (std::abs(denom) < 1e-12) return p;
  double s = glm::dot(p - r.origin, n) / denom;
  return r.origin + r.dir * s;
}

glm::vec2 Camera::project(const glm::dvec3& p, const Rect& vp) const {
  glm::dvec3 rel = p - eye();
  double z = glm::dot(rel, forward());
  if (z <= 0) return {-1e9f, -1e9f};
  double t = std::tan(glm::radians(fov_y_deg) / 2);
  double nx = glm::dot(rel, right()) / (z * t * vp.aspect());
  double ny = glm::dot(rel, up()) / (z * t);
  return {float(vp.x + (nx + 1) * 0.5 * vp.w), float(vp.y + (1 - ny) * 0.5 * vp.h)};
}

}  // namespace bmd::viewer
