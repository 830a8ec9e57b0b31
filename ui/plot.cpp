#include "ui/plot.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <unordered_map>

#include "ui/studio_model.hpp"

namespace ph::ui {

std::string fmt(double v, const char* f) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// ------------------------------------------------------------------ layout -------------------------------

PlotLayout plot_layout(const Box& frame, const PlotText& t, float line, const std::function<float(const std::string&)>& width) {
  PlotLayout L;
  const float pad = 3.0f, gap = 8.0f, swatch = 0.8f * line + 4.0f;  // a legend entry: swatch, name
  // the band above: the y title at the left, the legend's entries right-aligned after it, wrapping
  const float inner_x0 = frame.x0 + pad, inner_x1 = frame.x1 - pad;
  float y = frame.y0 + pad;
  const float title_w = std::min(width(t.y_label), inner_x1 - inner_x0);
  L.y_label = {inner_x0, y, inner_x0 + title_w, y + line};
  std::vector<float> ws;
  for (const std::string& n : t.legend) ws.push_back(swatch + width(n));
  std::size_t i = 0;
  float row_left = L.y_label.x1 + gap;  // the first row starts after the title
  int rows = t.y_label.empty() && t.legend.empty() ? 0 : 1;
  while (i < ws.size()) {
    std::size_t j = i;  // the entries [i, j) on this row
    float used = 0;
    while (j < ws.size() && (j == i ? 0 : used + gap) + ws[j] <= inner_x1 - row_left) used += (j == i ? 0 : gap) + ws[j], ++j;
    if (j == i) {
      if (row_left > inner_x0) {  // not even one beside the title: a row of its own
        row_left = inner_x0, y += line, ++rows;
        continue;
      }
      used = std::min(ws[i], inner_x1 - inner_x0), j = i + 1;  // wider than the plot: alone, cut
    }
    float x = inner_x1 - used;
    for (std::size_t k = i; k < j; ++k) {
      const float w = std::min(ws[k], inner_x1 - x);
      L.legend.push_back({x, y, x + w, y + line});
      x += w + gap;
    }
    i = j;
    if (i < ws.size()) row_left = inner_x0, y += line, ++rows;
  }
  const float top = frame.y0 + pad + rows * line + (rows ? pad : 0);
  // the band below: x's range at the ends, its title between them or on the next row
  const float xmin_w = width(t.x_min), xmax_w = width(t.x_max), xl_w = width(t.x_label);
  const float left = pad + std::max(width(t.y_max), width(t.y_min)) + pad;
  const float ax0 = frame.x0 + left, ax1 = frame.x1 - pad;
  const float centre = 0.5f * (ax0 + ax1);
  const float lab0 = std::max(centre - 0.5f * xl_w, ax0), lab1 = std::min(lab0 + xl_w, ax1);
  const bool own_row = lab0 < ax0 + xmin_w + gap || lab1 > ax1 - xmax_w - gap;
  const float bottom = line + (own_row ? line : 0.0f) + pad;
  L.area = {ax0, top, ax1, frame.y1 - bottom};
  if (L.area.y1 < L.area.y0 + 1) L.area.y1 = L.area.y0 + 1;
  const float by = L.area.y1 + 1;
  L.x_min = {ax0, by, std::min(ax0 + xmin_w, ax1), by + line};
  L.x_max = {std::max(ax1 - xmax_w, L.x_min.x1 + 1), by, ax1, by + line};
  const float ly = own_row ? by + line : by;
  L.x_label = own_row ? Box{std::max(frame.x0 + pad, centre - 0.5f * xl_w), ly, std::min(frame.x1 - pad, centre + 0.5f * xl_w), ly + line}
                      : Box{lab0, ly, lab1, ly + line};
  // the y range in the left margin, right-aligned: max at the area's top, min at its bottom
  const float mx = ax0 - pad;
  L.y_max = {mx - width(t.y_max), L.area.y0, mx, L.area.y0 + line};
  L.y_min = {mx - width(t.y_min), std::max(L.area.y1 - line, L.y_max.y1), mx, std::max(L.area.y1, L.y_max.y1 + line)};
  return L;
}

Box place_beside(const Box& item, float w, float h, const Box& d, float gap) {
  const auto clamp_x = [&](float x) { return std::clamp(x, d.x0, std::max(d.x0, d.x1 - w)); };
  const auto clamp_y = [&](float y) { return std::clamp(y, d.y0, std::max(d.y0, d.y1 - h)); };
  const Box below{clamp_x(item.x0), item.y1 + gap, clamp_x(item.x0) + w, item.y1 + gap + h};
  const Box above{clamp_x(item.x0), item.y0 - gap - h, clamp_x(item.x0) + w, item.y0 - gap};
  const Box right{item.x1 + gap, clamp_y(item.y0), item.x1 + gap + w, clamp_y(item.y0) + h};
  const Box left{item.x0 - gap - w, clamp_y(item.y0), item.x0 - gap, clamp_y(item.y0) + h};
  for (const Box& b : {below, above, right, left})
    if (b.inside(d)) return b;
  const float x = clamp_x(item.x0), y = clamp_y(item.y1 + gap);
  return {x, y, x + w, y + h};
}

namespace {
Box item_box() {
  const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
  return {a.x, a.y, b.x, b.y};
}
}  // namespace

namespace {
struct ShownTip {
  int frame = -1;
  TipPlacement at;
};
struct FieldRects {
  int frame = -1;
  std::vector<std::pair<std::string, Box>> rects;
};
}  // namespace

struct WidgetState {
  ShownTip tip;
  FieldRects fields;
  std::unordered_map<ImGuiID, std::string> editing;  // the text of each field being edited
  Box last_area;
};

WidgetScope::WidgetScope() : state_(new WidgetState) { ImGui::GetIO().UserData = state_; }
WidgetScope::~WidgetScope() {
  if (ImGui::GetCurrentContext() && ImGui::GetIO().UserData == state_) ImGui::GetIO().UserData = nullptr;
  delete state_;
}

namespace {
WidgetState& widgets() {
  void* p = ImGui::GetCurrentContext() ? ImGui::GetIO().UserData : nullptr;
  if (!p) {
    std::fprintf(stderr, "phstudio: internal error: a widget drawn without a WidgetScope (ui/plot.hpp)\n");
    std::abort();
  }
  return *static_cast<WidgetState*>(p);
}
}  // namespace

std::optional<TipPlacement> last_tooltip() {
  const ShownTip& tip = widgets().tip;
  if (tip.frame < 0 || tip.frame != ImGui::GetFrameCount()) return std::nullopt;
  return tip.at;
}

void item_tip(const std::string& text) {
  if (!ImGui::IsItemHovered() || text.empty()) return;
  const ImGuiIO& io = ImGui::GetIO();
  const ImGuiStyle& st = ImGui::GetStyle();
  const float wrap = std::max(80.0f, std::min(32.0f * ImGui::GetFontSize(), io.DisplaySize.x - 16.0f - 2 * st.WindowPadding.x));
  const ImVec2 ts = ImGui::CalcTextSize(text.c_str(), nullptr, false, wrap);
  const float w = ts.x + 2 * st.WindowPadding.x + 2, h = ts.y + 2 * st.WindowPadding.y + 2;
  const Box item = item_box(), at = place_beside(item, w, h, {0, 0, io.DisplaySize.x, io.DisplaySize.y});
  widgets().tip = {ImGui::GetFrameCount(), {at, item}};
  ImGui::SetNextWindowPos(ImVec2(at.x0, at.y0), ImGuiCond_Always);
  ImGui::BeginTooltip();
  ImGui::PushTextWrapPos(ImGui::GetCursorPosX() + wrap);
  ImGui::TextUnformatted(text.c_str());
  ImGui::PopTextWrapPos();
  ImGui::EndTooltip();
}

// ------------------------------------------------------------------ numbers ------------------------------

const char* pressure_unit_name(PressureUnit u) { return u == PressureUnit::kPa ? "kPa" : "bar"; }
int pressure_exponent(PressureUnit u) { return u == PressureUnit::kPa ? -3 : -5; }
double pressure_in(double pa, PressureUnit u) { return u == PressureUnit::kPa ? pa / 1e3 : pa / 1e5; }

namespace {
FieldRects& field_registry() { return widgets().fields; }
void record_field(const char* label) {
  if (label[0] == '#' && label[1] == '#') return;  // a vector's components: no name of their own
  FieldRects& r = field_registry();
  if (r.frame != ImGui::GetFrameCount()) r.frame = ImGui::GetFrameCount(), r.rects.clear();
  for (const auto& [name, box] : r.rects)
    if (name == label) return;
  const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
  r.rects.push_back({label, {a.x, a.y, b.x, b.y}});
}
}  // namespace

std::vector<std::pair<std::string, Box>> field_rects() { return field_registry().rects; }
void record_item_rect(const char* label) { record_field(label); }

bool number_field(const char* label, double& v, int k, float width, std::string& error) {
  std::unordered_map<ImGuiID, std::string>& editing = widgets().editing;
  const ImGuiID id = ImGui::GetID(label);
  const auto it = editing.find(id);
  const std::string shown = it != editing.end() ? it->second : decimal_text(v, k);
  std::array<char, 64> buf{};
  std::snprintf(buf.data(), buf.size(), "%s", shown.c_str());
  ImGui::SetNextItemWidth(width);
  ImGui::InputText(label, buf.data(), buf.size(), ImGuiInputTextFlags_CharsScientific | ImGuiInputTextFlags_AutoSelectAll);
  record_field(label);
  const bool done = ImGui::IsItemDeactivatedAfterEdit();
  if (ImGui::IsItemActive()) editing[id] = buf.data();
  else if (it != editing.end()) editing.erase(id);
  if (!done) return false;
  const std::optional<double> x = parse_decimal(buf.data(), k);
  if (!x) {
    std::string name = label;
    name = name.substr(0, name.find("##"));
    error = name + ": '" + buf.data() + "' is not a number";
    return false;
  }
  if (std::memcmp(&*x, &v, sizeof v) == 0) return false;
  v = *x;
  return true;
}

bool vector_field(const char* label, double v[3], int k, float width, std::string& error) {
  ImGui::PushID(label);
  const float each = (width - 2 * ImGui::GetStyle().ItemInnerSpacing.x) / 3;
  bool changed = false;
  for (int c = 0; c < 3; ++c) {
    if (c) ImGui::SameLine(0, ImGui::GetStyle().ItemInnerSpacing.x);
    changed |= number_field(c == 0 ? "##x" : c == 1 ? "##y" : "##z", v[c], k, each, error);
  }
  ImGui::SameLine(0, ImGui::GetStyle().ItemInnerSpacing.x);
  std::string name = label;
  ImGui::TextUnformatted(name.substr(0, name.find("##")).c_str());
  ImGui::PopID();
  return changed;
}

// ------------------------------------------------------------------ plots --------------------------------

Box last_plot_area() { return widgets().last_area; }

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
  for (double v : x)
    if (std::isfinite(v)) xmin = std::min(xmin, v), xmax = std::max(xmax, v);
  for (const Series& s : series)
    for (double v : *s.y)
      if (std::isfinite(v)) ymin = std::min(ymin, v), ymax = std::max(ymax, v);
  if (limit) ymin = std::min(ymin, *limit), ymax = std::max(ymax, *limit);
  if (!(xmax >= xmin)) xmin = 0, xmax = 1;
  if (!(ymax >= ymin)) ymin = 0, ymax = 1;
  if (!(xmax > xmin)) xmax = xmin + 1;
  if (ymax - ymin < min_span) {  // round-off noise is not a curve: show it flat on a sensible scale
    const double c = 0.5 * (ymin + ymax);
    ymin = c - 0.5 * min_span, ymax = c + 0.5 * min_span;
  }
  if (!(ymax > ymin)) ymax = ymin + (std::abs(ymin) > 0 ? std::abs(ymin) * 0.1 : 1.0), ymin -= 1e-12;
  PlotText t{fmt(ymax), fmt(ymin), fmt(xmin), fmt(xmax), x_label, y_label, {}};
  for (const Series& s : series) t.legend.push_back(s.name);
  const PlotLayout L = plot_layout({p0.x, p0.y, p1.x, p1.y}, t, ImGui::GetTextLineHeight(), [](const std::string& s) { return ImGui::CalcTextSize(s.c_str()).x; });
  widgets().last_area = L.area;
  const ImVec2 a(L.area.x0, L.area.y0), b(L.area.x1, L.area.y1);
  dl->AddRect(ImVec2(a.x - 1, a.y - 1), ImVec2(b.x + 1, b.y + 1), IM_COL32(60, 62, 70, 255));
  const auto X = [&](double v) { return float(a.x + (v - xmin) / (xmax - xmin) * (b.x - a.x)); };
  const auto Y = [&](double v) { return float(b.y - (v - ymin) / (ymax - ymin) * (b.y - a.y)); };
  dl->PushClipRect(ImVec2(a.x - 1, a.y - 1), ImVec2(b.x + 1, b.y + 1), true);
  if (limit) dl->AddLine(ImVec2(a.x, Y(*limit)), ImVec2(b.x, Y(*limit)), IM_COL32(220, 80, 220, 160));
  for (const Series& s : series) {
    for (std::size_t i = 0; i + 1 < x.size() && i + 1 < s.y->size(); ++i) {
      const double y0 = (*s.y)[i], y1 = (*s.y)[i + 1];
      if (std::isfinite(y0) && std::isfinite(y1) && std::isfinite(x[i]) && std::isfinite(x[i + 1]))
        dl->AddLine(ImVec2(X(x[i]), Y(y0)), ImVec2(X(x[i + 1]), Y(y1)), s.color, 1.5f);
    }
  }
  dl->PopClipRect();
  const ImU32 text = IM_COL32(190, 190, 200, 255), title = IM_COL32(150, 150, 165, 255);
  const auto put = [&](const Box& box, ImU32 c, const std::string& s) {
    dl->PushClipRect(ImVec2(box.x0, box.y0), ImVec2(box.x1 + 1, box.y1), true);
    dl->AddText(ImVec2(box.x0, box.y0), c, s.c_str());
    dl->PopClipRect();
  };
  put(L.y_max, text, t.y_max), put(L.y_min, text, t.y_min), put(L.x_min, text, t.x_min), put(L.x_max, text, t.x_max);
  put(L.x_label, title, t.x_label), put(L.y_label, title, t.y_label);
  for (std::size_t i = 0; i < series.size() && i < L.legend.size(); ++i) {  // a swatch, then the name
    const Box& e = L.legend[i];
    const float sw = 0.8f * ImGui::GetTextLineHeight(), cy = 0.5f * (e.y0 + e.y1);
    dl->AddRectFilled(ImVec2(e.x0, cy - 0.5f * sw), ImVec2(e.x0 + sw, cy + 0.5f * sw), series[i].color, 2.0f);
    put({e.x0 + sw + 4, e.y0, e.x1, e.y1}, series[i].color, series[i].name);
  }
  if (hovered && !x.empty()) {
    const double mx = xmin + (ImGui::GetIO().MousePos.x - a.x) / (b.x - a.x) * (xmax - xmin);
    std::size_t i = 0;
    while (i + 1 < x.size() && x[i + 1] < mx) ++i;
    std::string s = std::string(x_label) + " = " + fmt(x[i]);
    for (const Series& sr : series)
      if (i < sr.y->size()) s += std::string("\n") + sr.name + " = " + fmt((*sr.y)[i]) + "  (" + y_label + ")";
    dl->AddLine(ImVec2(X(x[i]), a.y), ImVec2(X(x[i]), b.y), IM_COL32(255, 255, 255, 60));
    item_tip(s);
  }
  ImGui::PopID();
}

}  // namespace ph::ui
