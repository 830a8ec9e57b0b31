#pragma once
// Line plots drawn with ImGui's draw lists (Debian has no ImPlot), shared by the studio's panels.
#include <optional>
#include <string>
#include <vector>

#include <imgui.h>

namespace ph::ui {

std::string fmt(double v, const char* f = "%.4g");

struct Series {
  const std::vector<double>* y;
  ImU32 color;
  const char* name;
};

// A line plot of series against x, with its range, axis labels and a hover readout. Non-finite samples
// are skipped (never drawn). `limit`: a horizontal reference line; `min_span`: the least y range shown.
void plot(const char* id, const std::vector<double>& x, const std::vector<Series>& series, const char* x_label, const char* y_label,
          ImVec2 size, std::optional<double> limit = std::nullopt, double min_span = 0.0);

}  // namespace ph::ui
