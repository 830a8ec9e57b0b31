#pragma once
// What the fuzz targets check on every input, shared with the regression test that replays the seeds
// and every input a fuzzer ever crashed on (tests/fuzz/regressions/): decoding never crashes, and
// whatever decodes re-encodes to something that decodes to the same values.
#include <cstdlib>
#include <string>

#include "core/bridge_protocol.hpp"
#include "core/json_io.hpp"
#include "core/scene_json.hpp"

namespace ph::fuzz {

inline void require(bool ok) {
  if (!ok) std::abort();
}

inline void check_command(const std::string& bytes) {
  for (bridge::Codec c : {bridge::Codec::json, bridge::Codec::f64}) {
    Result<bridge::Command> a = bridge::decode_command(bytes, c);
    if (!a) {
      require(!a.error().message().empty());
      continue;
    }
    Result<std::string> e = bridge::encode(*a, c);
    require(e.ok());
    Result<bridge::Command> b = bridge::decode_command(*e, c);
    require(b.ok() && b->seq == a->seq && b->t == a->t && b->mode == a->mode && b->pressures == a->pressures);
  }
}

inline void check_telemetry(const std::string& bytes) {
  for (bridge::Codec c : {bridge::Codec::json, bridge::Codec::f64}) {
    Result<bridge::Telemetry> a = bridge::decode_telemetry(bytes, c);
    if (!a) {
      require(!a.error().message().empty());
      continue;
    }
    Result<std::string> e = bridge::encode(*a, c);
    if (!e) {  // json may carry what f64 cannot (a fault name) and may grow past 1472 bytes when re-encoded
      require(c == bridge::Codec::json);
      continue;
    }
    Result<bridge::Telemetry> b = bridge::decode_telemetry(*e, c);
    require(b.ok() && b->seq == a->seq && b->ack == a->ack && b->pressures == a->pressures && b->bend == a->bend && b->forces == a->forces &&
            b->markers == a->markers && b->faults == a->faults);
  }
}

inline void check_scene(const std::string& bytes) {
  Result<Json> j = parse_json_text(bytes, "scene");
  if (!j) return;
  Result<Scene> s = scene_from_json(*j);
  if (!s) {
    require(!s.error().message().empty());
    return;
  }
  // a valid scene writes out as JSON that reads back as a valid scene
  const OrderedJson out = scene_to_json(*s);
  require(all_finite(out));
  Result<Scene> again = scene_from_json(Json::parse(out.dump()));
  require(again.ok());
}

}  // namespace ph::fuzz
