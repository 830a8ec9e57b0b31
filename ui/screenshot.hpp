#pragma once
// Reads the current framebuffer and writes it as a PNG (stb_image_write, from Debian's libstb), and the
// studio's screenshot: the frame just drawn, again, offscreen at 1x or 2x, opaque or transparent.
#include <string>
#include <vector>

namespace ph::ui {

struct StudioApp;

// An offscreen framebuffer: an RGBA8 colour and a 24-bit depth renderbuffer (the headless target's and
// the screenshot's). make_offscreen creates and binds one of width x height pixels; false when GL finds it
// incomplete (it is still to be deleted). delete_offscreen frees all three.
struct Offscreen {
  unsigned int fbo = 0, color = 0, depth = 0;
};
bool make_offscreen(int width, int height, Offscreen& target);
void delete_offscreen(Offscreen& target);

// The largest side (pixels) an offscreen framebuffer may have here: the least of GL_MAX_RENDERBUFFER_SIZE
// and GL_MAX_VIEWPORT_DIMS (llvmpipe: 16384). capture_png refuses a scaled frame beyond it.
int max_offscreen_size();

// RGBA rows, top row first, of the current read framebuffer.
std::vector<unsigned char> read_pixels(int width, int height);
// "" on success, else why not.
std::string write_png(const std::string& path, int width, int height, const std::vector<unsigned char>& rgba);

// A video frame (File > Export video): the 3D view of `s` with view `v` (its camera, its overlays) alone,
// filling an offscreen framebuffer of width x height pixels, as RGBA rows, top row first, opaque; empty
// when GL finds the framebuffer incomplete. The GL framebuffer bound before is bound again after.
struct Studio;
struct ViewState;
class Renderer;
std::vector<unsigned char> draw_view_pixels(Renderer& renderer, const Studio& s, const ViewState& v, int width, int height);

// The studio's frame (the last studio_frame's 3D view and its ImGui draw data) drawn again into an
// offscreen framebuffer of scale x (fb_width x fb_height) pixels (scale 1, 2 or 4; refused, with the sizes
// and the limit, above max_offscreen_size()) and written as a PNG.
// Opaque (the default): every pixel's alpha is 255. Transparent: the 3D view's background has alpha 0,
// what is drawn over it its coverage (the colours un-premultiplied). "" on success, else why not.
// The GL framebuffer bound before is bound again after.
std::string capture_png(StudioApp& app, const std::string& path, int fb_width, int fb_height, int scale, bool transparent);
// The same frame's pixels (RGBA rows, top row first, scale x fb_width by scale x fb_height) without a file:
// the browser's screenshot, which the page encodes and downloads. "" or why not (rgba then empty).
std::string capture_pixels(StudioApp& app, int fb_width, int fb_height, int scale, bool transparent, std::vector<unsigned char>& rgba);

}  // namespace ph::ui
