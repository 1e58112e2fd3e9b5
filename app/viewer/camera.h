// Orbit camera as in MeshLab/Polyscope: trackball rotation about a target,
// pan in the view plane, zoom toward the point under the cursor.
#pragma once

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

namespace bmd::viewer {

// A rectangle of the window in framebuffer pixels, origin top-left.
struct Rect {
  float x = 0, y = 0, w = 1, h = 1;
  bool contains(glm::vec2 p) const { return p.x >= x && p.y >= y && p.x < x + w && p.y < y + h; }
  float aspect() const { return h > 0 ? w / h : 1.f; }
};

struct Ray {
  glm::dvec3 origin{0};
  glm::dvec3 dir{0, 0, -1};  // unit length
};

class Camera {
 public:
  glm::dvec3 target{0};
  double distance = 1;
  glm::dquat rotation{1, 0, 0, 0};  // camera-to-world
  double fov_y_deg = 40;
  // Scene bounds, for the clip planes only.
  glm::dvec3 scene_center{0};
  double scene_radius = 1;

  glm::dvec3 eye() const;
  glm::dvec3 up() const;
  glm::dvec3 right() const;
  glm::dvec3 forward() const;  // from eye toward target
  glm::mat4 view() const;
  glm::mat4 projection(float aspect) const;
  // For an image of `aspect` that must show at least what a viewport of
  // `shown_aspect` shows now (a screenshot of another shape than the window):
  // the vertical field widens when the image is narrower.
  glm::mat4 projection_containing(float aspect, float shown_aspect) const;

  // Frames the sphere (centre, radius) in a viewport of this aspect.
  void fit(const glm::dvec3& centre, double radius, float aspect);
  // Tighter: frames the box as seen from the current direction.
  void fit_box(const glm::dvec3& lo, const glm::dvec3& hi, float aspect);
  // Trackball between two cursor positions given in the viewport's pixels.
  void rotate(glm::vec2 from, glm::vec2 to, const Rect& viewport);
  // Pan so the scene follows the cursor (delta in pixels).
  void pan(glm::vec2 delta, const Rect& viewport);
  // Zoom by `factor` (<1 closer) keeping `anchor` fixed on the screen.
  void zoom_toward(const glm::dvec3& anchor, double factor);
  // Moves the rotation centre to p without moving the eye's orientation.
  void set_center(const glm::dvec3& p);

  // Ray through a cursor position (framebuffer pixels) of `viewport`.
  Ray ray(glm::vec2 cursor, const Rect& viewport) const;
  // Where the cursor meets the plane through p facing the camera.
  glm::dvec3 on_view_plane(glm::vec2 cursor, const Rect& viewport, const glm::dvec3& p) const;
  // Window position (framebuffer pixels) of a world point.
  glm::vec2 project(const glm::dvec3& p, const Rect& viewport) const;
};

}  // namespace bmd::viewer
