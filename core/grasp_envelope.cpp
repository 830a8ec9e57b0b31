// The grasp envelope: the grid of caps, one grasp on each, the verdicts and the summary.
#include "core/grasp_envelope.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/grasp_json.hpp"
#include "core/validation.hpp"

namespace ph::gripper {

std::vector<double> Sweep::values() const {
  std::vector<double> v;
  for (int i = 0; i < count; ++i) v.push_back(count == 1 ? from : from + (to - from) * i / (count - 1));
  return v;
}

Result<Sweep> parse_sweep(const std::string& text, const std::string& option, double lo, double hi) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= text.size(); ++i)
    if (i == text.size() || text[i] == ':') parts.push_back(text.substr(start, i - start)), start = i + 1;
  if (parts.size() != 1 && parts.size() != 3) return Error{option, text, "must be A:B:N (from, to, count) or a single value"};
  const auto number = [&](const std::string& s, double& out) -> bool {
    char* end = nullptr;
    out = std::strtod(s.c_str(), &end);
    return !s.empty() && end == s.c_str() + s.size() && std::isfinite(out);
  };
  Sweep w;
  if (!number(parts[0], w.from)) return Error{option, text, "'" + parts[0] + "' is not a number"};
  w.to = w.from;
  if (parts.size() == 3) {
    double n = 0;
    if (!number(parts[1], w.to)) return Error{option, text, "'" + parts[1] + "' is not a number"};
    if (!number(parts[2], n) || n != std::floor(n) || n < 1 || n > 50) return Error{option, text, "its count '" + parts[2] + "' must be a whole number from 1 to 50"};
    w.count = static_cast<int>(n);
  }
  for (double v : {w.from, w.to})
    if (v < lo || v > hi) return Error{option, text, "must lie within [" + format_number(lo) + ", " + format_number(hi) + "]"};
  if (w.count > 1 && !(w.to > w.from)) return Error{option, text, "needs to > from when the count is above 1"};
  return w;
}

const char* cap_shape_name(CapShape s) { return s == CapShape::ellipsoid ? "ellipsoid" : s == CapShape::contour ? "contour" : "sphere"; }

std::vector<EnvelopeCap> envelope_caps(const EnvelopeSpec& spec, const CapSpec& base) {
  std::vector<EnvelopeCap> caps;
  const std::vector<double> d = spec.diameters.values(), z = spec.depths.values(), rim = spec.rims.values();
  for (std::size_t s = 0; s < spec.shapes.size(); ++s)
    for (std::size_t i = 0; i < d.size(); ++i)
      for (std::size_t j = 0; j < z.size(); ++j)
        for (std::size_t k = 0; k < rim.size(); ++k) {
          EnvelopeCap c;
          c.cap = base;
          c.cap.contour.clear();
          c.cap.shape = spec.shapes[s];
          c.cap.diameter = d[i];
          c.cap.height = spec.shapes[s] == CapShape::ellipsoid ? spec.ellipsoid_ratio * 0.5 * d[i] : 0.0;
          c.cap.depth = z[j];
          c.cap.rim_angle = rim[k] * kRodPi / 180.0;
          c.shape = static_cast<int>(s), c.diameter = static_cast<int>(i), c.depth = static_cast<int>(j), c.rim = static_cast<int>(k);
          caps.push_back(c);
        }
  return caps;
}

namespace {

// A refusal's physical cause, from start_grasp's reason.
std::string refusal_cause(const std::string& message) {
  if (message.find("slide") != std::string::npos) return "slide_stop";
  if (message.find("too short") != std::string::npos) return "finger_too_short";
  if (message.find("above the palm") != std::string::npos) return "cap_above_palm";
  return "refused";
}

}  // namespace

EnvelopeRow envelope_row(const GraspScene& base, const EnvelopeSpec& spec, const EnvelopeCap& cap) {
  GraspScene scene = base;
  scene.cap = cap.cap;
  scene.push.reset();
  if (spec.push > 0) {
    const double a = spec.push_direction * kRodPi / 180.0;
    PushSpec p;
    p.force = spec.push * Vec3(std::cos(a), std::sin(a), 0.0);
    scene.push = p;
  }
  EnvelopeRow row;
  row.cap = cap;
  const Result<GraspResult> r = simulate_grasp(scene);
  if (!r) {
    row.refused = true;
    row.causes.push_back(refusal_cause(r.error().message()));
    row.messages.push_back(r.error().message());
    return row;
  }
  row.holds = r->holds;
  row.causes = r->causes;
  row.messages = r->messages;
  for (const FingerResult& f : r->fingers) {
    row.worst_shape = std::max(row.worst_shape, f.achieved_error / f.length);
    row.worst_force = std::max(row.worst_force, f.max_force_deviation_after_push);
  }
  row.rated_load = r->rated_load;
  return row;
}

OrderedJson envelope_row_json(const EnvelopeRow& row) {
  OrderedJson cap = {{"shape", cap_shape_name(row.cap.cap.shape)}, {"diameter", row.cap.cap.diameter}};
  if (row.cap.cap.shape == CapShape::ellipsoid) cap["height"] = row.cap.cap.height;
  cap["depth"] = row.cap.cap.depth;
  cap["rim_angle_deg"] = row.cap.cap.rim_angle * 180.0 / kRodPi;
  OrderedJson j;
  j["cap"] = cap;
  j["index"] = {row.cap.shape, row.cap.diameter, row.cap.depth, row.cap.rim};
  j["holds"] = row.holds;
  j["refused"] = row.refused;
  j["causes"] = row.causes;
  j["messages"] = row.messages;
  j["worst_shape_error"] = row.worst_shape;
  j["worst_force_deviation"] = row.worst_force;
  OrderedJson rated = OrderedJson::array();
  for (const RatedLoad& l : row.rated_load) rated.push_back({{"direction_deg", l.angle * 180.0 / kRodPi}, {"load", l.load}, {"limit", l.limit}});
  j["rated_load"] = rated;
  return j;
}

OrderedJson envelope_summary_json(const EnvelopeSpec& spec, const std::vector<EnvelopeRow>& rows) {
  std::map<std::string, int> by_cause;
  int holds = 0, refused = 0;
  std::vector<double> least;
  std::vector<double> angles;
  for (const EnvelopeRow& r : rows) {
    holds += r.holds;
    refused += r.refused;
    std::vector<std::string> seen = r.causes;
    std::sort(seen.begin(), seen.end());
    seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
    for (const std::string& c : seen) ++by_cause[c];
    if (!r.holds) continue;
    if (least.empty()) least.assign(r.rated_load.size(), INFINITY);
    for (std::size_t k = 0; k < r.rated_load.size() && k < least.size(); ++k) {
      least[k] = std::min(least[k], r.rated_load[k].load);
      if (angles.size() <= k) angles.push_back(r.rated_load[k].angle);
    }
  }
  OrderedJson causes = OrderedJson::object();
  for (const auto& [c, n] : by_cause) causes[c] = n;
  OrderedJson rated = OrderedJson::array();
  for (std::size_t k = 0; k < least.size() && k < angles.size(); ++k) rated.push_back({{"direction_deg", angles[k] * 180.0 / kRodPi}, {"load", least[k]}});
  OrderedJson shapes = OrderedJson::array();
  for (CapShape s : spec.shapes) shapes.push_back(cap_shape_name(s));
  OrderedJson s;
  s["caps"] = rows.size();
  s["holds"] = holds;
  s["refused"] = refused;
  s["hold_rate"] = rows.empty() ? 0.0 : static_cast<double>(holds) / static_cast<double>(rows.size());
  s["by_cause"] = causes;
  s["rated_load"] = rated;  // the least over the caps that hold, per direction (N)
  s["diameters"] = {spec.diameters.from, spec.diameters.to, spec.diameters.count};
  s["depths"] = {spec.depths.from, spec.depths.to, spec.depths.count};
  s["rims_deg"] = {spec.rims.from, spec.rims.to, spec.rims.count};
  s["shapes"] = shapes;
  s["push"] = spec.push;
  s["push_direction_deg"] = spec.push_direction;
  return OrderedJson{{"summary", s}};
}

}  // namespace ph::gripper
