#pragma once
// A recorded bridge session (the JSON Lines log of phstudio bridge and the studio's Bridge panel,
// docs/bridge-protocol.md "The log"), read back for replay: what was sent and received when.
#include <optional>
#include <string>
#include <vector>

#include "core/bridge_protocol.hpp"
#include "core/result.hpp"

namespace ph::bridge {

struct Recording {
  struct Rx {
    double t;
    std::string verdict;               // accepted, duplicate, out_of_order, stale, malformed
    std::optional<Telemetry> packet;   // absent when malformed
  };
  struct Tx {
    double t;
    Command packet;
  };
  std::vector<Rx> rx;
  std::vector<Tx> tx;
  std::vector<std::pair<double, std::string>> events;
  double duration = 0.0;
  std::size_t skipped = 0;  // lines that were not a log entry (a crash's cut last line), skipped
};

// Reads a log's text. Refuses a text with no entry at all; a line cut by a crash is skipped and counted.
Result<Recording> read_recording(const std::string& text);

// The last accepted telemetry and the last command at or before t (none before the first).
const Recording::Rx* telemetry_at(const Recording& r, double t);
const Recording::Tx* command_at(const Recording& r, double t);
// The time of the next packet either way after t (for single steps); t when there is none.
double next_packet_time(const Recording& r, double t);

}  // namespace ph::bridge
