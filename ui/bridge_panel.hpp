#pragma once
// The studio's Bridge panel (docs/bridge-protocol.md, "The console"): connect to a rig, arm, run, hold,
// vent, e-stop (also F9, whatever has focus), commanded against measured pressures per channel with
// their limits, the link's rates, latency and loss, the measured shape over the model's, the shape
// errors of thesis 4.5, and the replay of a recorded session with a time scrubber. The transport is
// the platform's (app/bridge_console: BridgeHost); replay drives the view only, never a rig.
#include <optional>
#include <string>
#include <vector>

#include "core/bridge_control.hpp"
#include "core/bridge_log.hpp"
#include "core/bridge_safety.hpp"
#include "core/json_io.hpp"

namespace ph::ui {

struct BridgeConnect {
  std::string rig = "127.0.0.1:5005";
  bridge::Codec codec = bridge::Codec::json;
  std::string log;  // "" : no log file
  double watchdog = 0.0;  // s; 0: the rig's default (safety_for: 0.1 s)
};

// What the panel shows of a live link, copied from the loop's thread.
struct BridgeSnapshot {
  bool connected = false;
  std::string rig, codec;
  bridge::ConsoleState state;
  bool live = false;  // telemetry within the watchdog period
  std::optional<bridge::Telemetry> last;
  std::vector<double> limits;
  double rx_rate = 0, tx_rate = 0, latency_ms = 0, loss = 0;
  long sent = 0, received = 0;
  std::vector<std::pair<double, std::string>> events;  // the latest, oldest first
};

class BridgeHost {
 public:
  virtual ~BridgeHost() = default;
  // "" when connected, else why not.
  virtual std::string connect(const BridgeConnect& c, const bridge::ShapeGoal& goal, const bridge::SafetyConfig& safety) = 0;
  virtual void disconnect() = 0;
  virtual void request(bridge::Request r) = 0;
  virtual void set_goal(const bridge::ShapeGoal& g) = 0;
  virtual BridgeSnapshot snapshot() const = 0;
};

struct BridgeReplay {
  bridge::Recording recording;
  std::string file;
  double t = 0.0, rate = 1.0;
  bool playing = false, loop = false;
};

// The panel's own state (in StudioApp).
struct BridgeUi {
  BridgeConnect connect;
  std::string message;                     // the last refusal or error
  std::optional<bridge::ShapeGoal> goal;   // of the shape when connected (follows the arm's edits)
  std::vector<Vec3> goal_polygon;          // the control points the goal was made from
  std::optional<BridgeReplay> replay;
  BridgeSnapshot snap;                     // this frame's
  std::optional<bridge::MeasuredShape> measured;
};

}  // namespace ph::ui
