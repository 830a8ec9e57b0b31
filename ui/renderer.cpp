#include "ui/renderer.hpp"

#include <algorithm>
#include <cmath>

#include "generated/shaders_embedded.hpp"
#include "core/backbone.hpp"
#include "core/bernstein.hpp"
#include "core/gauss_lobatto.hpp"
#include "core/ph_curve.hpp"
#include "ui/gl.hpp"

namespace ph::ui {
namespace {

constexpr double kPi = 3.14159265358979323846;
using Color = std::array<float, 4>;

Vertex vert(const Vec3& p, const Vec3& n, const Color& c) {
  return {{float(p.x()), float(p.y()), float(p.z())}, {float(n.x()), float(n.y()), float(n.z())}, {c[0], c[1], c[2], c[3]}};
}

void line(std::vector<Vertex>& out, const Vec3& a, const Vec3& b, const Color& c) {
  out.push_back(vert(a, Vec3::UnitZ(), c)), out.push_back(vert(b, Vec3::UnitZ(), c));
}

void polyline(std::vector<Vertex>& out, const std::vector<Vec3>& p, const Color& c) {
  for (std::size_t i = 0; i + 1 < p.size(); ++i) line(out, p[i], p[i + 1], c);
}

// Any unit vector perpendicular to t.
Vec3 perpendicular(const Vec3& t) {
  const Vec3 a = std::abs(t.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  return t.cross(a).normalized();
}

// A tube of `radius` along the samples, its frame carried by projection (no twist), one colour per sample.
void tube(std::vector<Vertex>& out, const std::vector<Vec3>& p, const std::vector<Vec3>& t, double radius, const std::vector<Color>& colors) {
  constexpr int sides = 14;
  if (p.size() < 2) return;
  Vec3 u = perpendicular(t[0]);
  std::vector<std::array<Vec3, sides>> rings(p.size()), normals(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    u = (u - u.dot(t[i]) * t[i]);
    if (u.norm() < 1e-9) u = perpendicular(t[i]);
    u.normalize();
    const Vec3 w = t[i].cross(u);
    for (int k = 0; k < sides; ++k) {
      const double a = 2 * kPi * k / sides;
      normals[i][k] = std::cos(a) * u + std::sin(a) * w;
      rings[i][k] = p[i] + radius * normals[i][k];
    }
  }
  for (std::size_t i = 0; i + 1 < p.size(); ++i)
    for (int k = 0; k < sides; ++k) {
      const int k1 = (k + 1) % sides;
      out.push_back(vert(rings[i][k], normals[i][k], colors[i])), out.push_back(vert(rings[i + 1][k], normals[i + 1][k], colors[i + 1]));
      out.push_back(vert(rings[i + 1][k1], normals[i + 1][k1], colors[i + 1]));
      out.push_back(vert(rings[i][k], normals[i][k], colors[i])), out.push_back(vert(rings[i + 1][k1], normals[i + 1][k1], colors[i + 1]));
      out.push_back(vert(rings[i][k1], normals[i][k1], colors[i]));
    }
}

void sphere(std::vector<Vertex>& out, const Vec3& c, double r, const Color& color, int n = 16) {
  const auto at = [&](int i, int j) {
    const double th = kPi * i / n, ph = 2 * kPi * j / (2 * n);
    return Vec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
  };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < 2 * n; ++j) {
      const Vec3 a = at(i, j), b = at(i + 1, j), d = at(i + 1, j + 1), e = at(i, j + 1);
      out.push_back(vert(c + r * a, a, color)), out.push_back(vert(c + r * b, b, color)), out.push_back(vert(c + r * d, d, color));
      out.push_back(vert(c + r * a, a, color)), out.push_back(vert(c + r * d, d, color)), out.push_back(vert(c + r * e, e, color));
    }
}

// An axis-aligned box in the frame (x along heading), centre c, half sizes h.
void box(std::vector<Vertex>& out, const Vec3& c, const Vec3& h, double heading, const Color& color) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(heading, Vec3::UnitZ()).toRotationMatrix();
  for (int axis = 0; axis < 3; ++axis)
    for (int sgn = -1; sgn <= 1; sgn += 2) {
      const Vec3 n = sgn * Vec3::Unit(axis), a = Vec3::Unit((axis + 1) % 3), b = Vec3::Unit((axis + 2) % 3);
      const auto corner = [&](double x, double y) { return Vec3(c + R * (n.cwiseProduct(h) + x * a.cwiseProduct(h) + y * b.cwiseProduct(h))); };
      const Vec3 nn = R * n;
      out.push_back(vert(corner(-1, -1), nn, color)), out.push_back(vert(corner(1, -1), nn, color)), out.push_back(vert(corner(1, 1), nn, color));
      out.push_back(vert(corner(-1, -1), nn, color)), out.push_back(vert(corner(1, 1), nn, color)), out.push_back(vert(corner(-1, 1), nn, color));
    }
}

void circle(std::vector<Vertex>& out, const Vec3& c, const Vec3& u, const Vec3& w, double r, const Color& color) {
  const int n = 64;
  for (int k = 0; k < n; ++k) {
    const double a = 2 * kPi * k / n, b = 2 * kPi * (k + 1) / n;
    line(out, c + r * (std::cos(a) * u + std::sin(a) * w), c + r * (std::cos(b) * u + std::sin(b) * w), color);
  }
}

unsigned compile(unsigned type, const std::string& src, std::string& log) {
  const unsigned sh = glCreateShader(type);
  const char* text = src.c_str();
  glShaderSource(sh, 1, &text, nullptr);
  glCompileShader(sh);
  GLint ok = 0;
  glGetShaderiv(sh, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char buf[2048];
    glGetShaderInfoLog(sh, sizeof buf, nullptr, buf);
    log = buf;
    glDeleteShader(sh);
    return 0;
  }
  return sh;
}

unsigned link(const std::string& header, const char* vs, const char* fs, std::string& log) {
  const unsigned v = compile(GL_VERTEX_SHADER, header + vs, log);
  if (!v) return 0;
  const unsigned f = compile(GL_FRAGMENT_SHADER, header + fs, log);
  if (!f) return 0;
  const unsigned p = glCreateProgram();
  glAttachShader(p, v), glAttachShader(p, f);
  glLinkProgram(p);
  glDeleteShader(v), glDeleteShader(f);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char buf[2048];
    glGetProgramInfoLog(p, sizeof buf, nullptr, buf);
    log = buf;
    return 0;
  }
  return p;
}

double scene_radius(const Studio& s, Vec3& center) {
  Eigen::AlignedBox3d box;
  for (const Vec3& p : s.derived.points) box.extend(p);
  box.extend(s.doc.scene.target.point);
  for (const Obstacle& o : s.doc.scene.obstacles) box.extend(o.center + Vec3::Constant(o.radius)), box.extend(o.center - Vec3::Constant(o.radius));
  center = box.center();
  return std::max(0.5 * box.diagonal().norm(), 0.05);
}

}  // namespace

std::array<float, 4> curvature_color(double r) {
  if (!(r >= 0.0)) r = 0.0;
  if (r > 1.0 + 1e-9) return {0.85f, 0.15f, 0.75f, 1.0f};  // beyond kappa_max
  const Color stops[3] = {{0.20f, 0.40f, 0.90f, 1.0f}, {0.20f, 0.75f, 0.35f, 1.0f}, {0.95f, 0.55f, 0.10f, 1.0f}};
  const double x = std::min(r, 1.0) * 2.0;
  const int i = std::min(static_cast<int>(x), 1);
  const float f = static_cast<float>(x - i);
  Color c;
  for (int k = 0; k < 4; ++k) c[k] = stops[i][k] * (1 - f) + stops[i + 1][k] * f;
  return c;
}

std::array<float, 4> tip_error_color(double e, double tol) {
  const double x = std::clamp(std::log10(std::max(e, 1e-300) / std::max(tol, 1e-300)) / 2.0, 0.0, 1.0);  // 0 at tol, 1 at 100 tol
  const Color stops[3] = {{0.25f, 0.90f, 0.35f, 1.0f}, {0.95f, 0.90f, 0.20f, 1.0f}, {0.95f, 0.25f, 0.20f, 1.0f}};
  const int i = std::min(static_cast<int>(x * 2.0), 1);
  const float f = static_cast<float>(x * 2.0 - i);
  Color c;
  for (int k = 0; k < 4; ++k) c[k] = stops[i][k] * (1 - f) + stops[i + 1][k] * f;
  return c;
}

Trail build_trail(const Studio& s, double ghost_every) {
  Trail tr;
  const int shown = std::min(s.run.playhead, timeline_size(s) - 1);
  if (shown < 0) return tr;
  const std::vector<PlanStep>& steps = s.run.timeline->steps;
  const int stride = std::max(1, (shown + kTrailMaxPoints) / kTrailMaxPoints);  // ceil((shown + 1) / max)
  for (int i = 0; i <= shown; i += stride) tr.steps.push_back(i);
  if (tr.steps.back() != shown) tr.steps.push_back(shown);
  for (int i : tr.steps) tr.base.push_back(steps[i].base), tr.tip.push_back(steps[i].tip), tr.tip_error.push_back(steps[i].tip_error);
  const double dt = s.doc.scene.planner.dt;
  if (ghost_every > 0 && dt > 0) {
    const int asked = std::max(1, static_cast<int>(std::min(std::round(ghost_every / dt), 1e9)));
    const int every = std::max(asked, (shown + kTrailMaxGhosts) / kTrailMaxGhosts);  // ceil((shown + 1) / max)
    for (int i = 0; i <= shown; i += every) {
      tr.ghost_steps.push_back(i);
      const std::vector<Vec3>& P = steps[i].control_points;
      std::vector<Vec3> curve;
      for (int j = 0; j <= 64 && !P.empty(); ++j) {  // de Casteljau on the Bezier points
        std::vector<Vec3> q = P;
        const double u = j / 64.0;
        for (std::size_t r = q.size() - 1; r > 0; --r)
          for (std::size_t k = 0; k < r; ++k) q[k] = (1 - u) * q[k] + u * q[k + 1];
        curve.push_back(q[0]);
      }
      tr.ghosts.push_back(std::move(curve));
    }
  }
  return tr;
}

Camera frame_scene(const Studio& s, PresetView v, double aspect) {
  Vec3 c;
  const double r = scene_radius(s, c);
  return preset_camera(v, c, r / std::min(1.0, std::max(aspect, 0.1)));  // a tall viewport: back off by its width
}

FrameGeometry build_geometry(const Studio& s, const ViewState& v) {
  FrameGeometry g;
  const Scene& sc = s.doc.scene;
  const Derived& d = s.derived;
  const Overlays& o = v.overlays;
  // the time of the step shown (the arm, the target and the obstacles together), not of the next step
  const double L = sc.robot.length, t = s.run.last ? s.run.last->t : s.run.planner.step * sc.planner.dt;
  // ground grid and axes
  if (o.grid) {
    Vec3 c;
    const double r = scene_radius(s, c), step = std::pow(10.0, std::floor(std::log10(std::max(r, 0.02))) ) / 2;
    const double ext = std::ceil(1.5 * r / step) * step, z = 0.0;
    const Color gc{0.55f, 0.58f, 0.62f, 1.0f};
    for (double x = -ext; x <= ext + 1e-12; x += step) {
      line(g.scene_lines, Vec3(std::round(c.x() / step) * step + x, c.y() - ext, z), Vec3(std::round(c.x() / step) * step + x, c.y() + ext, z), gc);
      line(g.scene_lines, Vec3(c.x() - ext, std::round(c.y() / step) * step + x, z), Vec3(c.x() + ext, std::round(c.y() / step) * step + x, z), gc);
    }
  }
  if (o.axes) {
    const double a = 0.25 * L;
    line(g.scene_lines, Vec3::Zero(), Vec3(a, 0, 0), {0.9f, 0.2f, 0.2f, 1}), line(g.scene_lines, Vec3::Zero(), Vec3(0, a, 0), {0.2f, 0.8f, 0.2f, 1});
    line(g.scene_lines, Vec3::Zero(), Vec3(0, 0, a), {0.2f, 0.3f, 0.95f, 1});
  }
  // the base: a box for the mobile base, a plate for a fixed one
  // where the shown arm was computed (the planner moves the base after each step's arm)
  const Vec3 base = s.run.last ? s.run.last->base : s.run.planner.base;
  const double heading = s.run.last ? s.run.last->heading : s.run.planner.heading;
  if (sc.robot.kind == RobotKind::mobile) {
    const double h = std::max(base.z() - 0.02, 0.02);
    box(g.opaque, Vec3(base.x(), base.y(), 0.5 * h), Vec3(0.18, 0.15, 0.5 * h), heading, {0.45f, 0.47f, 0.5f, 1});
  } else {
    box(g.opaque, base - 0.02 * L * world_direction(sc, heading), Vec3(0.12 * L, 0.12 * L, 0.02 * L), 0.0, {0.45f, 0.47f, 0.5f, 1});
  }
  // the arm, coloured by curvature [3.29] against kappa_max(s) [3.46]
  BackboneOptions bound;
  bound.length = L, bound.kappa_max = sc.robot.kappa_max, bound.kappa_profile = sc.robot.kappa_profile;
  std::vector<Color> colors;
  for (std::size_t i = 0; i < d.s.size(); ++i) colors.push_back(curvature_color(d.kappa[i] / bound.kappa_at(std::min(d.s[i], L))));
  tube(g.opaque, d.points, d.tangents, 0.04 * L, colors);
  // target and obstacles (where they are now)
  const PotentialField f = field_at(sc, t);
  sphere(g.on_top, f.target, 0.03 * L, v.target_selected ? Color{0.6f, 1.0f, 0.6f, 1} : Color{0.1f, 0.75f, 0.25f, 1}, 10);
  for (std::size_t i = 0; i < f.obstacles.size(); ++i) {
    const Obstacle& ob = f.obstacles[i];
    const bool sel = v.selected_obstacle && *v.selected_obstacle == static_cast<int>(i);
    sphere(g.opaque, ob.center, ob.radius, sel ? Color{0.95f, 0.45f, 0.35f, 1} : Color{0.78f, 0.25f, 0.22f, 1});
    if (o.influence) sphere(g.transparent, ob.center, ob.radius + ob.influence, {0.9f, 0.5f, 0.3f, 0.18f});
  }
  // GL polygon and its handles [3.32]
  const std::vector<Vec3>& gl = s.doc.shape.polygon;
  if (o.gl_polygon) {
    polyline(g.lines, gl, {1.0f, 0.85f, 0.2f, 1});
    for (std::size_t k = 0; k < gl.size(); ++k) {
      const bool hot = (v.hovered_point && *v.hovered_point == static_cast<int>(k)) || (v.selected_point && *v.selected_point == static_cast<int>(k));
      Color c = k == 0 ? Color{0.6f, 0.6f, 0.6f, 1} : hot ? Color{1.0f, 1.0f, 0.6f, 1} : Color{1.0f, 0.8f, 0.1f, 1};
      if (v.boundary_flash && hot) c = {1.0f, 0.2f, 0.2f, 1};
      sphere(g.on_top, gl[k], (hot ? 0.034 : 0.025) * L, c, 10);
    }
  }
  if (!v.measured_curve.empty()) polyline(g.lines, v.measured_curve, {0.2f, 0.95f, 1.0f, 1});  // measured (the Bridge panel)
  for (const Vec3& m : v.measured_markers) sphere(g.on_top, m, 0.015 * L, {1.0f, 0.55f, 0.1f, 1}, 8);
  if (o.bezier_polygon) {
    polyline(g.lines, d.control_points, {0.55f, 0.75f, 1.0f, 1});
    for (const Vec3& p : d.control_points) g.points.push_back(vert(p, Vec3::UnitZ(), {0.55f, 0.75f, 1.0f, 1}));
  }
  if (o.gl_nodes) {  // p(xi_k) at the GL nodes, xi_k = (1 + t_k) / 2 with t_k on [-1, 1] [3.31]
    const GaussLobattoRule& rule = gauss_lobatto_cached(5);
    for (double x : rule.nodes) g.points.push_back(vert(point(s.doc.shape.curve, 0.5 * (1.0 + x)), Vec3::UnitZ(), {1.0f, 0.5f, 0.9f, 1}));  // [-1, 1] -> xi
  }
  if (o.hodograph) {  // p'(xi) / 7 from the base: its Bezier points are the polygon's edges [3.4]
    std::vector<Vec3> h;
    for (int i = 0; i <= 64; ++i) h.push_back(gl.front() + hodograph(s.doc.shape.curve, i / 64.0) / 7.0);
    polyline(g.lines, h, {0.4f, 0.95f, 0.95f, 1});
  }
  if (o.curvature_comb) {
    const double scale = 0.15 * L / std::max(sc.robot.kappa_max, 1e-9);
    for (std::size_t i = 0; i < d.points.size(); i += 2) line(g.lines, d.points[i], d.points[i] - scale * d.kappa[i] * d.normals[i], {0.9f, 0.4f, 0.9f, 1});
  }
  if (o.osculating_circle && v.osculating_sample && *v.osculating_sample < static_cast<int>(d.points.size())) {
    const int i = *v.osculating_sample;
    if (d.kappa[i] > 1e-9 && d.normals[i].norm() > 0.5)
      circle(g.lines, d.points[i] + d.normals[i] / d.kappa[i], d.normals[i], d.tangents[i], 1.0 / d.kappa[i], {0.95f, 0.95f, 0.95f, 1});
  }
  if (o.backbone && s.run.last) polyline(g.lines, s.run.last->backbone.points, {0.95f, 0.3f, 0.3f, 1});
  if (o.trail || o.ghost_arms) {  // the run's trail (issue 21), in the scene (depth tested)
    const Trail tr = build_trail(s, o.ghost_arms ? o.ghost_every : 0.0);
    if (o.trail && tr.base.size() > 1) {
      polyline(g.scene_lines, tr.base, {0.85f, 0.85f, 0.95f, 1});
      for (std::size_t i = 0; i + 1 < tr.tip.size(); ++i) line(g.scene_lines, tr.tip[i], tr.tip[i + 1], tip_error_color(tr.tip_error[i + 1], sc.planner.tolerance));
    }
    for (const std::vector<Vec3>& arm : tr.ghosts) polyline(g.scene_lines, arm, {0.70f, 0.72f, 0.80f, 0.55f});
  }
  // the guided planner's route for the base, on the ground plane (cyan; dashed grey when it found none)
  const GuideRoute& route = s.run.planner.route;
  if (o.route && sc.robot.kind == RobotKind::mobile && sc.planner.mode == PlannerMode::guided && route.points.size() > 1) {
    if (route.found) {
      polyline(g.lines, route.points, {0.3f, 0.9f, 1.0f, 1});
    } else {
      for (std::size_t k = 0; k + 1 < route.points.size(); k += 2) line(g.lines, route.points[k], route.points[k + 1], {0.6f, 0.6f, 0.6f, 1});
    }
  }
  if (o.ghosts)
    for (std::size_t b = 0; b < d.branches.size(); ++b) {
      if (static_cast<int>(b) == d.branch) continue;
      std::vector<Vec3> p;
      for (int i = 0; i <= 64; ++i) p.push_back(point(d.branches[b].curve, i / 64.0));
      polyline(g.lines, p, {0.75f, 0.75f, 0.85f, 0.8f});
    }
  return g;
}

std::optional<std::string> Renderer::init(bool gles) {
  const std::string header = gles ? "#version 300 es\nprecision highp float;\n" : "#version 330 core\n";
  std::string log;
  mesh_program_ = link(header, shaders::mesh_vert, shaders::mesh_frag, log);
  if (!mesh_program_) return "the mesh shader does not compile: " + log;
  line_program_ = link(header, shaders::line_vert, shaders::line_frag, log);
  if (!line_program_) return "the line shader does not compile: " + log;
  glGenVertexArrays(1, &vao_);
  glGenBuffers(1, &vbo_);
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  glEnableVertexAttribArray(0), glEnableVertexAttribArray(1), glEnableVertexAttribArray(2);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex), reinterpret_cast<void*>(offsetof(Vertex, p)));
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex), reinterpret_cast<void*>(offsetof(Vertex, n)));
  glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, sizeof(Vertex), reinterpret_cast<void*>(offsetof(Vertex, c)));
  glBindVertexArray(0);
  return std::nullopt;
}

void Renderer::upload(const std::vector<Vertex>& v) {
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(Vertex)), v.data(), GL_STREAM_DRAW);
}

void Renderer::draw(const Studio& s, const ViewState& v, int fb_width, int fb_height) {
  if (fb_width <= 0 || fb_height <= 0) return;
  glViewport(0, 0, fb_width, fb_height);
  if (transparent) glClearColor(0.0f, 0.0f, 0.0f, 0.0f);  // premultiplied over nothing (ui/screenshot.cpp un-premultiplies)
  else glClearColor(0.13f, 0.14f, 0.16f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  if (v.vw <= 0 || v.vh <= 0) return;
  const FrameGeometry g = build_geometry(s, v);
  const double far_plane = std::max(100.0, 4.0 * v.camera.distance + 10.0);
  const Eigen::Matrix4f vp = (projection_matrix(v.camera, double(v.vw) / v.vh, 1e-3 * v.camera.distance, far_plane) * view_matrix(v.camera)).cast<float>();
  const Vec3 light = eye(v.camera) - v.camera.target + Vec3(0, 0, 0.5 * v.camera.distance);
  glViewport(v.vx, fb_height - v.vy - v.vh, v.vw, v.vh);  // GL's origin is the bottom left
  glEnable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
#ifndef __EMSCRIPTEN__
  glEnable(GL_PROGRAM_POINT_SIZE);  // gl_PointSize (always on in ES 3.0)
#endif
  // a scaled screenshot's lines as wide as its handles are large (2x, 4x: the same picture at more pixels),
  // within what this GL draws (llvmpipe: up to 255 px; WebGL: 1)
  GLfloat widths[2] = {1.0f, 1.0f};
  glGetFloatv(GL_ALIASED_LINE_WIDTH_RANGE, widths);
  glLineWidth(std::clamp(point_scale, widths[0], std::max(widths[0], widths[1])));
  glBindVertexArray(vao_);
  const auto draw_with = [&](unsigned program, const std::vector<Vertex>& verts, GLenum mode) {
    if (verts.empty()) return;
    glUseProgram(program);
    glUniformMatrix4fv(glGetUniformLocation(program, "u_view_projection"), 1, GL_FALSE, vp.data());
    if (program == mesh_program_) glUniform3f(glGetUniformLocation(program, "u_light"), float(light.x()), float(light.y()), float(light.z()));
    else glUniform1f(glGetUniformLocation(program, "u_point_size"), 7.0f * point_scale);
    upload(verts);
    glDrawArrays(mode, 0, static_cast<GLsizei>(verts.size()));
  };
  draw_with(mesh_program_, g.opaque, GL_TRIANGLES);
  draw_with(line_program_, g.scene_lines, GL_LINES);
  glEnable(GL_BLEND);
  // colour: over; alpha: a + (1 - a) alpha_dst, so an opaque frame stays opaque under the shells (the
  // plain SRC_ALPHA factor on alpha too made it fall to 0.55 there: a washed-out PNG)
  glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  glDepthMask(GL_FALSE);
  draw_with(mesh_program_, g.transparent, GL_TRIANGLES);
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
  // the overlays and the handles on top of the solid scene: what lies along the arm's centreline
  // (polygons, nodes, backbone, ghosts, GL points) would otherwise hide inside the tube
  glClear(GL_DEPTH_BUFFER_BIT);
  draw_with(line_program_, g.lines, GL_LINES);
  draw_with(line_program_, g.points, GL_POINTS);
  draw_with(mesh_program_, g.on_top, GL_TRIANGLES);
  glBindVertexArray(0);
  glUseProgram(0);
  glLineWidth(1.0f);
  glViewport(0, 0, fb_width, fb_height);
}

void Renderer::shutdown() {
  if (vbo_) glDeleteBuffers(1, &vbo_);
  if (vao_) glDeleteVertexArrays(1, &vao_);
  if (mesh_program_) glDeleteProgram(mesh_program_);
  if (line_program_) glDeleteProgram(line_program_);
  vbo_ = vao_ = mesh_program_ = line_program_ = 0;
}

}  // namespace ph::ui
