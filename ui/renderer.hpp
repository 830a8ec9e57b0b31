#pragma once
// The viewport renderer: draws a studio (core scene + derived state) with OpenGL 3.3 core / ES 3.0
// into the current framebuffer. Knows no window system: the desktop window, the EGL headless target and
// the browser canvas all call the same draw().
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "ui/camera.hpp"
#include "ui/studio_model.hpp"

namespace ph::ui {

// The overlays, each one toggle away (View panel; their tooltips cite the thesis).
struct Overlays {
  bool grid = true, axes = true;
  bool influence = true;        // obstacles' influence shells rho0 [3.47]
  bool bezier_polygon = false;  // the septic's 8 Bezier control points [3.26]
  bool gl_polygon = true;       // the Gauss-Lobatto polygon r_0..r_5 [3.32] (the handles)
  bool gl_nodes = false;        // the GL nodes p(t_k) on the curve
  bool hodograph = false;       // p'(xi) / 7, drawn from the base [3.4]
  bool curvature_comb = false;  // -kappa N at the samples [3.29]
  bool osculating_circle = false;  // radius 1/kappa at the sample under the cursor
  bool backbone = false;        // the sliding-mode backbone [3.52-3.54] next to its PH model
  bool route = true;            // the guided planner's route for the base (core/guide.hpp)
  bool ghosts = false;          // the other septics with this GL polygon, with their energies
  bool trail = true;            // the base's and the tip's paths up to the step shown (the tip's by tip error)
  bool ghost_arms = false;      // the arm every ghost_every seconds of the run (the thesis's Fig. 3.7/3.12)
  double ghost_every = 1.0;     // s
};

// The view state: the only state the UI owns.
struct ViewState {
  Camera camera;
  Overlays overlays;
  std::optional<int> hovered_point, selected_point;  // GL points 1..5
  std::optional<int> selected_obstacle;
  bool target_selected = false;
  std::optional<int> osculating_sample;  // sample index under the cursor
  bool boundary_flash = false;           // the last drag stopped at the realizable boundary
  // The 3D viewport inside the framebuffer (pixels, origin top left), between the side panels.
  int vx = 0, vy = 0, vw = 1, vh = 1;
  // The Bridge panel's measured shape (world frame): the rig's markers and the PH curve through them.
  std::vector<Vec3> measured_markers, measured_curve;
};

// RGBA of the curvature colour map at kappa / kappa_max (0 blue, 0.5 green, 1 orange; above 1 magenta:
// beyond the bound).
std::array<float, 4> curvature_color(double ratio);

// A camera that frames the scene (arm, target, obstacles).
Camera frame_scene(const Studio& s, PresetView v, double aspect = 1.0);  // aspect = viewport width / height

struct Vertex {
  float p[3], n[3], c[4];
};

class Renderer {
 public:
  // Compiles the programs; `gles` selects the ES 3.0 version line. An error message on failure.
  std::optional<std::string> init(bool gles);
  // Clears the framebuffer and draws the scene into the viewport rectangle of `v`.
  void draw(const Studio& s, const ViewState& v, int fb_width, int fb_height);
  void shutdown();
  ~Renderer() = default;
  // A screenshot's settings (ui/screenshot.cpp): a transparent background (clear to alpha 0), and the
  // handles' point size and the lines' width scaled with the image (2x: twice the pixels).
  bool transparent = false;
  float point_scale = 1.0f;

 private:
  unsigned mesh_program_ = 0, line_program_ = 0, vao_ = 0, vbo_ = 0;
  void upload(const std::vector<Vertex>& v);
};

// The trail (issue 21): the plan's base and tip at the timeline's steps 0..playhead (every step while
// they are at most kTrailMaxPoints, else every k-th and the step shown), the tip error at each, and the
// ghost arms: the ROM curve (its 8 Bezier points [3.26], 65 points along it) at the steps t = 0, N, 2N, ...
// (N: ghost_every in steps, raised to ceil((playhead + 1) / kTrailMaxGhosts) so there are at most
// kTrailMaxGhosts of them).
struct Trail {
  std::vector<int> steps;
  std::vector<Vec3> base, tip;
  std::vector<double> tip_error;
  std::vector<std::vector<Vec3>> ghosts;
  std::vector<int> ghost_steps;  // the step of each ghost
};
constexpr int kTrailMaxPoints = 4000;
constexpr int kTrailMaxGhosts = 200;
Trail build_trail(const Studio& s, double ghost_every);  // ghost_every <= 0: no ghost arms
// The tip trail's colour: green within the planner's tolerance, yellow at 10 x, red from 100 x (log scale).
std::array<float, 4> tip_error_color(double error, double tolerance);

// The geometry draw() sends, built on the CPU (exposed for tests: no GL needed).
struct FrameGeometry {
  std::vector<Vertex> opaque, scene_lines, transparent;  // the scene, depth tested
  std::vector<Vertex> lines, points, on_top;            // overlays and handles, drawn over it
};
FrameGeometry build_geometry(const Studio& s, const ViewState& v);

}  // namespace ph::ui
