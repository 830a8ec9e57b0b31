#pragma once
// Reads the current framebuffer and writes it as a PNG (stb_image_write, from Debian's libstb), and the
// studio's screenshot: the frame just drawn, again, offscreen at 1x or 2x, opaque or transparent.
#include <string>
#include <vector>

namespace ph::ui {

struct StudioApp;

// RGBA rows, top row first, of the current read framebuffer.
std::vector<unsigned char> read_pixels(int width, int height);
// "" on success, else why not.
std::string write_png(const std::string& path, int width, int height, const std::vector<unsigned char>& rgba);

// The studio's frame (the last studio_frame's 3D view and its ImGui draw data) drawn again into an
// offscreen framebuffer of scale x (fb_width x fb_height) pixels (scale 1 or 2) and written as a PNG.
// Opaque (the default): every pixel's alpha is 255. Transparent: the 3D view's background has alpha 0,
// what is drawn over it its coverage (the colours un-premultiplied). "" on success, else why not.
// The GL framebuffer bound before is bound again after.
std::string capture_png(StudioApp& app, const std::string& path, int fb_width, int fb_height, int scale, bool transparent);

}  // namespace ph::ui
