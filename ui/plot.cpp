#include "ui/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace ph::ui {

std::string fmt(double v, const char* f) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

void plot(const char* id, const std::vector<double>& x, const std::vector<Series>& series, const char* x_label, const char* y_label,
          ImVec2 size, std::optional<double> limit, double min_span) {
  ImGui::PushID(id);
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  ImGui::InvisibleButton("plot", size);
  const bool hovered = ImGui::IsItemHovered();
  const ImVec2 p1(p0.x + size.x, p0.y + size.y);
  dl->AddRectFilled(p0, p1, IM_COL32(28, 30, 34, 255));
  dl->AddRect(p0, p1, IM_COL32(90, 90, 100, 255));
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  for (double v : x) xmin = std::min(xmin, v), xmax = std::max(xmax, v);
  for (const Series& s : series)
    for (double v : *s.y)
      if (std::isfinite(v)) ymin = std::min(ymin, v), ymax = std::max(ymax, v);
  if (limit) ymin = std::min(ymin, *limit), ymax = std::max(ymax, *limit);
  if (!(xmax > xmin)) xmax = xmin + 1;
  if (ymax - ymin < min_span) {  // round-off noise is not a curve: show it flat on a sensible scale
    const double c = 0.5 * (ymin + ymax);
    ymin = c - 0.5 * min_span, ymax = c + 0.5 * min_span;
  }
  if (!(ymax > ymin)) ymax = ymin + (std::abs(ymin) > 0 ? std::abs(ymin) * 0.1 : 1.0), ymin -= 1e-12;
  const float left = 48, bottom = 16;
  const ImVec2 a(p0.x + left, p0.y + 4), b(p1.x - 4, p1.y - bottom);
  const auto X = [&](double v) { return float(a.x + (v - xmin) / (xmax - xmin) * (b.x - a.x)); };
  const auto Y = [&](double v) { return float(b.y - (v - ymin) / (ymax - ymin) * (b.y - a.y)); };
  if (limit) dl->AddLine(ImVec2(a.x, Y(*limit)), ImVec2(b.x, Y(*limit)), IM_COL32(220, 80, 220, 160));
  for (const Series& s : series) {
    for (std::size_t i = 0; i + 1 < x.size() && i + 1 < s.y->size(); ++i) {
      const double y0 = (*s.y)[i], y1 = (*s.y)[i + 1];
      if (std::isfinite(y0) && std::isfinite(y1)) dl->AddLine(ImVec2(X(x[i]), Y(y0)), ImVec2(X(x[i + 1]), Y(y1)), s.color, 1.5f);
    }
  }
  const ImU32 text = IM_COL32(190, 190, 200, 255);
  dl->AddText(ImVec2(p0.x + 2, a.y), text, fmt(ymax).c_str());
  dl->AddText(ImVec2(p0.x + 2, b.y - 14), text, fmt(ymin).c_str());
  dl->AddText(ImVec2(a.x, b.y + 1), text, fmt(xmin).c_str());
  const std::string xm = fmt(xmax);
  dl->AddText(ImVec2(b.x - ImGui::CalcTextSize(xm.c_str()).x, b.y + 1), text, xm.c_str());
  const std::string lab = std::string(y_label) + "  vs  " + x_label;
  dl->AddText(ImVec2(a.x + 0.5f * (b.x - a.x) - 0.5f * ImGui::CalcTextSize(lab.c_str()).x, b.y + 1), IM_COL32(150, 150, 165, 255), lab.c_str());
  float lx = b.x - 4;
  for (auto it = series.rbegin(); it != series.rend(); ++it) {  // the legend at the top right
    lx -= ImGui::CalcTextSize(it->name).x;
    dl->AddText(ImVec2(lx, a.y), it->color, it->name);
    lx -= 10;
  }
  if (hovered && !x.empty()) {
    const double mx = xmin + (ImGui::GetIO().MousePos.x - a.x) / (b.x - a.x) * (xmax - xmin);
    std::size_t i = 0;
    while (i + 1 < x.size() && x[i + 1] < mx) ++i;
    std::string t = std::string(x_label) + " = " + fmt(x[i]);
    for (const Series& s : series)
      if (i < s.y->size()) t += std::string("\n") + s.name + " = " + fmt((*s.y)[i]);
    ImGui::SetTooltip("%s", t.c_str());
    dl->AddLine(ImVec2(X(x[i]), a.y), ImVec2(X(x[i]), b.y), IM_COL32(255, 255, 255, 60));
  }
  ImGui::PopID();
}

}  // namespace ph::ui
