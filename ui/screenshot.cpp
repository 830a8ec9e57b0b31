#include "ui/screenshot.hpp"

#include <stb/stb_image_write.h>

#include "ui/gl.hpp"

namespace ph::ui {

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
  if (!stbi_write_png(path.c_str(), w, h, 4, rgba.data(), w * 4)) return "cannot write " + path;
  return "";
}

}  // namespace ph::ui
