#include "core/bridge_log.hpp"

#include <algorithm>
#include <sstream>

#include "core/json_io.hpp"

namespace ph::bridge {

Result<Recording> read_recording(const std::string& text) {
  Recording r;
  std::istringstream in(text);
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    Result<Json> j = parse_json_text(line, "line " + std::to_string(n));
    if (!j || !j->is_object() || !j->contains("t") || !(*j)["t"].is_number()) {
      ++r.skipped;
      continue;
    }
    const double t = (*j)["t"].get<double>();
    r.duration = std::max(r.duration, t);
    const std::string dir = j->value("dir", "");
    if (j->contains("event") && (*j)["event"].is_string()) {
      r.events.emplace_back(t, (*j)["event"].get<std::string>());
    } else if (dir == "rx") {
      Recording::Rx x{t, j->value("verdict", ""), std::nullopt};
      if (j->contains("packet")) {
        Json p = (*j)["packet"];
        p["type"] = "telemetry";
        Result<Telemetry> tel = decode_telemetry(p.dump(), Codec::json);
        if (tel) x.packet = *tel;
      }
      r.rx.push_back(x);
    } else if (dir == "tx" && j->contains("packet")) {
      Json p = (*j)["packet"];
      p["type"] = "command";
      Result<Command> c = decode_command(p.dump(), Codec::json);
      if (c) r.tx.push_back({t, *c});
      else ++r.skipped;
    } else {
      ++r.skipped;
    }
  }
  if (r.rx.empty() && r.tx.empty() && r.events.empty()) return Error{"log", std::to_string(n) + " lines", "holds no entry of a bridge log"};
  return r;
}

const Recording::Rx* telemetry_at(const Recording& r, double t) {
  const Recording::Rx* best = nullptr;
  for (const Recording::Rx& x : r.rx) {
    if (x.t > t) break;
    if (x.verdict == "accepted" && x.packet) best = &x;
  }
  return best;
}

const Recording::Tx* command_at(const Recording& r, double t) {
  const auto it = std::upper_bound(r.tx.begin(), r.tx.end(), t, [](double v, const Recording::Tx& x) { return v < x.t; });
  return it == r.tx.begin() ? nullptr : &*(it - 1);
}

double next_packet_time(const Recording& r, double t) {
  double best = t;
  const auto rx = std::upper_bound(r.rx.begin(), r.rx.end(), t, [](double v, const Recording::Rx& x) { return v < x.t; });
  const auto tx = std::upper_bound(r.tx.begin(), r.tx.end(), t, [](double v, const Recording::Tx& x) { return v < x.t; });
  if (rx != r.rx.end()) best = rx->t;
  if (tx != r.tx.end() && (best == t || tx->t < best)) best = tx->t;
  return best;
}

}  // namespace ph::bridge
