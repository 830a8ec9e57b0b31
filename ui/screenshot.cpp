#include "ui/screenshot.hpp"

#include "ui/gl.hpp"  // first: the GL prototypes

#include <imgui.h>
#ifndef __EMSCRIPTEN__
#include <stb/stb_image_write.h>  // a browser has no files: its PNG is the page's (web/shell.js)
#endif
#include <backends/imgui_impl_opengl3.h>

#include <algorithm>

#include "ui/studio_ui.hpp"

namespace ph::ui {

bool make_offscreen(int w, int h, Offscreen& t) {
  glGenFramebuffers(1, &t.fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, t.fbo);
  glGenRenderbuffers(1, &t.color);
  glBindRenderbuffer(GL_RENDERBUFFER, t.color);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, t.color);
  glGenRenderbuffers(1, &t.depth);
  glBindRenderbuffer(GL_RENDERBUFFER, t.depth);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, t.depth);
  return glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
}

void delete_offscreen(Offscreen& t) {
  glDeleteFramebuffers(1, &t.fbo), glDeleteRenderbuffers(1, &t.color), glDeleteRenderbuffers(1, &t.depth);
  t = {};
}

int max_offscreen_size() {
  GLint renderbuffer = 0, viewport[2] = {0, 0};
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &renderbuffer);
  glGetIntegerv(GL_MAX_VIEWPORT_DIMS, viewport);
  return std::min({static_cast<int>(renderbuffer), static_cast<int>(viewport[0]), static_cast<int>(viewport[1])});
}

std::vector<unsigned char> read_pixels(int w, int h) {
  std::vector<unsigned char> px(static_cast<std::size_t>(w) * h * 4), out(px.size());
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, px.data());
  for (int y = 0; y < h; ++y)  // GL's rows start at the bottom
    std::copy(px.begin() + static_cast<std::ptrdiff_t>(h - 1 - y) * w * 4, px.begin() + static_cast<std::ptrdiff_t>(h - y) * w * 4,
              out.begin() + static_cast<std::ptrdiff_t>(y) * w * 4);
  return out;
}

std::string write_png(const std::string& path, int w, int h, const std::vector<unsigned char>& rgba) {
  if (static_cast<std::size_t>(w) * h * 4 != rgba.size()) return "the image has the wrong size";
#ifdef __EMSCRIPTEN__
  return "cannot write " + path + ": a browser has no files";
#else
  if (!stbi_write_png(path.c_str(), w, h, 4, rgba.data(), w * 4)) return "cannot write " + path;
  return "";
#endif
}

std::string capture_png(StudioApp& app, const std::string& path, int fb_w, int fb_h, int scale, bool transparent) {
  std::vector<unsigned char> px;
  if (std::string why = capture_pixels(app, fb_w, fb_h, scale, transparent, px); !why.empty()) return why;
  return write_png(path, fb_w * scale, fb_h * scale, px);
}

std::string capture_pixels(StudioApp& app, int fb_w, int fb_h, int scale, bool transparent, std::vector<unsigned char>& px) {
  if (scale != 1 && scale != 2 && scale != 4) return "screenshot: the scale must be 1, 2 or 4, not " + std::to_string(scale);
  const int W = fb_w * scale, H = fb_h * scale;
  const int limit = max_offscreen_size();
  if (W > limit || H > limit)
    return "screenshot: " + std::to_string(scale) + "x of " + std::to_string(fb_w) + " x " + std::to_string(fb_h) + " is " + std::to_string(W) + " x " +
           std::to_string(H) + " pixels, above this GL's largest framebuffer side of " + std::to_string(limit) +
           " (GL_MAX_RENDERBUFFER_SIZE, GL_MAX_VIEWPORT_DIMS): use a smaller scale or size";
  GLint before = 0;
  glGetIntegerv(GL_FRAMEBUFFER_BINDING, &before);
  Offscreen target;
  const bool complete = make_offscreen(W, H, target);
  std::string why;
  px.clear();
  if (!complete) {
    why = "screenshot: the " + std::to_string(W) + " x " + std::to_string(H) + " offscreen framebuffer is incomplete";
  } else {
    ViewState v = app.view;  // the same view, every pixel size times the scale
    v.vx *= scale, v.vy *= scale, v.vw *= scale, v.vh *= scale;
    app.renderer.transparent = transparent, app.renderer.point_scale = static_cast<float>(scale);
    app.renderer.draw(app.studio, v, W, H);
    app.renderer.transparent = false, app.renderer.point_scale = 1.0f;
    if (ImDrawData* dd = ImGui::GetDrawData(); dd && dd->Valid) {  // the panels, rasterised at the scale
      const ImVec2 keep = dd->FramebufferScale;
      dd->FramebufferScale = ImVec2(keep.x * scale, keep.y * scale);
      ImGui_ImplOpenGL3_RenderDrawData(dd);
      dd->FramebufferScale = keep;
    }
    px = read_pixels(W, H);
    for (std::size_t i = 0; i < px.size(); i += 4) {
      if (!transparent) {
        px[i + 3] = 255;
      } else if (px[i + 3] > 0 && px[i + 3] < 255) {  // premultiplied over nothing: back to straight alpha
        for (int c = 0; c < 3; ++c) px[i + c] = static_cast<unsigned char>(std::min(255, (px[i + c] * 255 + px[i + 3] / 2) / px[i + 3]));
      }
    }
  }
  glBindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(before));
  delete_offscreen(target);
  return why;
}

std::vector<unsigned char> draw_view_pixels(Renderer& renderer, const Studio& s, const ViewState& view, int w, int h) {
  GLint before = 0;
  glGetIntegerv(GL_FRAMEBUFFER_BINDING, &before);
  Offscreen target;
  std::vector<unsigned char> px;
  if (make_offscreen(w, h, target)) {
    ViewState v = view;  // the 3D view alone, the whole frame (render --panels off)
    v.vx = v.vy = 0, v.vw = w, v.vh = h;
    renderer.draw(s, v, w, h);
    px = read_pixels(w, h);
    for (std::size_t i = 3; i < px.size(); i += 4) px[i] = 255;
  }
  glBindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(before));
  delete_offscreen(target);
  return px;
}

}  // namespace ph::ui
