#pragma once
// Line plots drawn with ImGui's draw lists (Debian has no ImPlot), the number fields and the tooltips
// shared by the studio's panels and the Gripper window.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <imgui.h>

namespace ph::ui {

std::string fmt(double v, const char* f = "%.4g");

// ---- boxes: where labels, legends and tooltips go (pure, tested without ImGui) -------------------------

struct Box {
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  float w() const { return x1 - x0; }
  float h() const { return y1 - y0; }
  bool overlaps(const Box& b) const { return x0 < b.x1 && b.x0 < x1 && y0 < b.y1 && b.y0 < y1; }
  bool inside(const Box& b) const { return x0 >= b.x0 && y0 >= b.y0 && x1 <= b.x1 && y1 <= b.y1; }
};

// A plot's texts and where they go: the curves are drawn only inside `area`; every text box lies in the
// frame, outside the area, and no two overlap. The y axis's title and the legend share a band above the
// area (the legend right-aligned, wrapped onto more rows when it does not fit beside the title); the y
// range's labels in a left margin as wide as the wider; x's range at the ends of a band below, its title
// centred between them, or on a row of its own when it would touch them.
struct PlotText {
  std::string y_max, y_min, x_min, x_max, x_label, y_label;
  std::vector<std::string> legend;
};
struct PlotLayout {
  Box area, y_max, y_min, x_min, x_max, x_label, y_label;
  std::vector<Box> legend;  // one per legend entry: its colour swatch and name
};
PlotLayout plot_layout(const Box& frame, const PlotText& t, float line_height, const std::function<float(const std::string&)>& width);

// Where a tooltip of `size` goes for an item at `item` on a display: below the item, else above, else
// right, else left of it (the first that fits the display whole), its x (or y) clamped to the display;
// never over the item when any of those fits. When none fits, it is clamped into the display.
Box place_beside(const Box& item, float w, float h, const Box& display, float gap = 4.0f);

// A tooltip for the last item, beside it (place_beside), wrapped at min(32 em, display - 16 px).
void item_tip(const std::string& text);
// The tooltip item_tip placed in the last frame, and the item it describes (display pixels); nullopt when
// none was shown then (--dump-state's "tooltip", for tests that hover).
struct TipPlacement {
  Box tip, item;
};
std::optional<TipPlacement> last_tooltip();

// ---- numbers -------------------------------------------------------------------------------------------

// One pressure unit for every panel (View menu): the Pressures panel, the plots, the actuator's limit,
// the Bridge panel and the Gripper window alike.
enum class PressureUnit { bar, kPa };
const char* pressure_unit_name(PressureUnit u);
int pressure_exponent(PressureUnit u);  // the decimal shift from Pa: -5 for bar, -3 for kPa
double pressure_in(double pa, PressureUnit u);

// A number field editing v (a double, stored in SI) shown in units 10^-k of it (decimal_text and
// parse_decimal of ui/studio_model.hpp: what is shown reads back exactly; what is typed is stored
// exactly). The value is taken when the field is left after an edit (Enter, Tab, a click elsewhere);
// Escape gives the old text back. Returns true when v changed; `error` gets why a typed text was refused.
bool number_field(const char* label, double& v, int k, float width, std::string& error);
// Where each number field was drawn in the last frame (display pixels), by label, the first of each
// label (obstacle 0's "radius (m)"): --dump-state's "fields", for tests that click into them.
std::vector<std::pair<std::string, Box>> field_rects();
// The last item's rectangle recorded with the fields' under `label` (a button, a menu, a dialog's field):
// where a real-input test clicks it (--dump-state's "fields").
void record_item_rect(const char* label);
// Three numbers on one line (a point, a velocity), each its own field; label after them.
bool vector_field(const char* label, double v[3], int k, float width, std::string& error);

// ---- the widgets' own state -----------------------------------------------------------------------------

// What the widgets above and below keep between calls: the tooltip shown this frame, the number fields'
// rectangles and their texts while being edited, the last plot's area. It belongs to whoever owns the
// ImGui context (the studio's app, a test), not to the program: WidgetScope attaches one to the current
// context (ImGuiIO::UserData) for its lifetime. A widget drawn without one aborts with a message.
struct WidgetState;
class WidgetScope {
 public:
  WidgetScope();
  ~WidgetScope();
  WidgetScope(const WidgetScope&) = delete;
  WidgetScope& operator=(const WidgetScope&) = delete;

 private:
  WidgetState* state_;
};

// ---- plots ---------------------------------------------------------------------------------------------

struct Series {
  const std::vector<double>* y;
  ImU32 color;
  const char* name;
};

// A line plot of series against x, with its range, axis labels (each with its unit) and a hover readout
// beside the plot. Non-finite samples are skipped (never drawn). `limit`: a horizontal reference line;
// `min_span`: the least y range shown. The texts are laid out by plot_layout.
void plot(const char* id, const std::vector<double>& x, const std::vector<Series>& series, const char* x_label, const char* y_label,
          ImVec2 size, std::optional<double> limit = std::nullopt, double min_span = 0.0);
// The curves' area of the last plot drawn (screen pixels): where a caller maps a click to x.
Box last_plot_area();

}  // namespace ph::ui
