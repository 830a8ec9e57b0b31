#pragma once
// Reads the current framebuffer and writes it as a PNG (stb_image_write, from Debian's libstb).
#include <string>
#include <vector>

namespace ph::ui {

// RGBA rows, top row first, of the current read framebuffer.
std::vector<unsigned char> read_pixels(int width, int height);
// "" on success, else why not.
std::string write_png(const std::string& path, int width, int height, const std::vector<unsigned char>& rgba);

}  // namespace ph::ui
