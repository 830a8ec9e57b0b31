#pragma once
// The grasp envelope (docs/gripper.md, "The envelope"): the grasp run over a grid of caps (size, depth,
// rim angle, sphere or ellipsoid), each with its verdict, its physical causes when it fails and its rated
// load per direction. `phstudio grasp-envelope` writes it as JSON Lines; the studio's Gripper window
// draws it as a map.
#include <string>
#include <vector>

#include "core/grasp.hpp"
#include "core/json_io.hpp"

namespace ph::gripper {

// from, from + step, ..., to: `count` values (count 1: from alone)
struct Sweep {
  double from = 0.0, to = 0.0;
  int count = 1;
  std::vector<double> values() const;
};
// "A:B:N" (or "A": one value), each within [lo, hi] in the option's unit, N from 1 to 50.
Result<Sweep> parse_sweep(const std::string& text, const std::string& option, double lo, double hi);

struct EnvelopeSpec {
  Sweep diameters{0.030, 0.060, 7};  // m
  Sweep depths{0.028, 0.036, 5};     // m: the widest point below the palm
  Sweep rims{120.0, 140.0, 3};       // deg from the top
  std::vector<CapShape> shapes{CapShape::sphere};
  double ellipsoid_ratio = 0.6;      // an ellipsoid's vertical semi-axis over its radius (the flat preset's)
  double push = 1.0;                 // N for 1 s from t = 3 s (0: none)
  double push_direction = 180.0;     // deg about z from +x: away from the thumb
};

struct EnvelopeCap {
  CapSpec cap;
  int shape = 0, diameter = 0, depth = 0, rim = 0;  // indices into the spec's lists
};
// Every cap of the grid (shape slowest, rim fastest), with the flesh of `base`.
std::vector<EnvelopeCap> envelope_caps(const EnvelopeSpec& spec, const CapSpec& base);

struct EnvelopeRow {
  EnvelopeCap cap;
  bool refused = false;              // the gripper cannot take it at all (its reason in messages)
  bool holds = false;
  std::vector<std::string> causes;   // physical causes: those of GraspResult, or finger_too_short, slide_stop, cap_above_palm
  std::vector<std::string> messages;
  double worst_shape = 0.0;          // the largest achieved error over the fingers, a fraction of each one's length
  double worst_force = 0.0;          // the largest force deviation after the push (relative)
  std::vector<RatedLoad> rated_load;
};
// The grasp of `base`'s gripper and control on one cap of the grid.
EnvelopeRow envelope_row(const GraspScene& base, const EnvelopeSpec& spec, const EnvelopeCap& cap);

OrderedJson envelope_row_json(const EnvelopeRow& row);
// {"summary": {caps, holds, refused, by_cause, rated_load (the least per direction over the caps that hold), ...}}
OrderedJson envelope_summary_json(const EnvelopeSpec& spec, const std::vector<EnvelopeRow>& rows);

const char* cap_shape_name(CapShape s);

}  // namespace ph::gripper
