#include "core/bridge_protocol.hpp"

#include <bit>
#include <cmath>
#include <cstring>

#include "core/json_io.hpp"
#include "core/validation.hpp"

namespace ph::bridge {

const std::vector<std::string> kFaultNames = {"watchdog", "overpressure", "sensor", "estop", "limit", "vented"};

namespace {

constexpr double kKindCommand = 1.0, kKindTelemetry = 2.0;
constexpr double kMaxSeq = 9007199254740992.0;  // 2^53: every integer below is exact in a double
constexpr std::size_t kCommandHeader = 7, kTelemetryHeader = 11;
constexpr std::size_t kMaxFaultName = 64, kMaxFaults = 16;

Error err(const std::string& field, const std::string& reason, const std::string& value = "") { return Error{field, value, reason}; }

// ------------------------------------------------------------------ f64 ------------------------------

void put(std::string& out, double v) {
  unsigned char b[8];
  std::memcpy(b, &v, 8);
  if constexpr (std::endian::native == std::endian::big)
    for (int i = 0; i < 4; ++i) std::swap(b[i], b[7 - i]);
  out.append(reinterpret_cast<const char*>(b), 8);
}

// The values of an f64 datagram, in host order, after the magic told the sender's byte order.
Result<std::vector<double>> f64_values(const std::string& bytes) {
  if (bytes.size() > kMaxDatagram) return err("datagram", "must be at most 1472 bytes", std::to_string(bytes.size()) + " bytes");
  if (bytes.size() % 8 != 0 || bytes.size() < 24)
    return err("datagram", "an f64 datagram is a whole number of float64 values, at least 3", std::to_string(bytes.size()) + " bytes");
  const std::size_t n = bytes.size() / 8;
  std::vector<double> v(n);
  const auto read = [&](bool swap) {
    for (std::size_t i = 0; i < n; ++i) {
      unsigned char b[8];
      std::memcpy(b, bytes.data() + 8 * i, 8);
      if (swap != (std::endian::native == std::endian::big))
        for (int k = 0; k < 4; ++k) std::swap(b[k], b[7 - k]);
      std::memcpy(&v[i], b, 8);
    }
  };
  read(false);  // little-endian, as specified
  if (v[0] != kMagic) read(true);  // a big-endian sender (some dSPACE set-ups)
  if (v[0] != kMagic) {
    read(false);
    return err("magic", "must be " + format_number(kMagic) + " (not an f64 frame of this protocol)", format_number(v[0]));
  }
  if (v[1] != kVersion) return err("version", "must be " + std::to_string(kVersion), format_number(v[1]));
  return v;
}

Result<std::uint64_t> seq_of(double x, const std::string& field) {
  if (!std::isfinite(x) || x < 0 || x >= kMaxSeq || x != std::floor(x)) return err(field, "must be an integer from 0 to 2^53", format_number(x));
  return static_cast<std::uint64_t>(x);
}

Result<int> count_of(double x, int max, const std::string& field) {
  if (!std::isfinite(x) || x < 0 || x > max || x != std::floor(x)) return err(field, "must be an integer from 0 to " + std::to_string(max), format_number(x));
  return static_cast<int>(x);
}

std::optional<Error> finite_all(const std::vector<double>& v, const std::string& field) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) return err(field + "[" + std::to_string(i) + "]", "must be finite", format_number(v[i]));
  return std::nullopt;
}

std::optional<Error> check_command(const Command& c) {
  if (c.seq >= static_cast<std::uint64_t>(kMaxSeq)) return err("seq", "must be below 2^53", std::to_string(c.seq));
  if (!std::isfinite(c.t)) return err("t", "must be finite", format_number(c.t));
  if (c.pressures.size() > kMaxChannels) return err("pressures", "at most " + std::to_string(kMaxChannels) + " channels", std::to_string(c.pressures.size()));
  return finite_all(c.pressures, "pressures");
}

std::optional<Error> check_telemetry(const Telemetry& t) {
  if (t.seq >= static_cast<std::uint64_t>(kMaxSeq)) return err("seq", "must be below 2^53", std::to_string(t.seq));
  if (t.ack >= static_cast<std::uint64_t>(kMaxSeq)) return err("ack", "must be below 2^53", std::to_string(t.ack));
  if (!std::isfinite(t.t)) return err("t", "must be finite", format_number(t.t));
  if (t.pressures.size() > kMaxChannels) return err("pressures", "at most " + std::to_string(kMaxChannels) + " channels", std::to_string(t.pressures.size()));
  if (t.bend.size() > kMaxSensors) return err("bend", "at most " + std::to_string(kMaxSensors) + " sensors", std::to_string(t.bend.size()));
  if (t.forces.size() > kMaxSensors) return err("forces", "at most " + std::to_string(kMaxSensors) + " sensors", std::to_string(t.forces.size()));
  if (t.markers.size() > kMaxMarkers) return err("markers", "at most " + std::to_string(kMaxMarkers) + " markers", std::to_string(t.markers.size()));
  if (t.faults.size() > kMaxFaults) return err("faults", "at most " + std::to_string(kMaxFaults) + " faults", std::to_string(t.faults.size()));
  for (const auto& [v, name] : {std::pair{&t.pressures, "pressures"}, {&t.bend, "bend"}, {&t.forces, "forces"}})
    if (auto e = finite_all(*v, name)) return e;
  for (std::size_t i = 0; i < t.markers.size(); ++i)
    if (!t.markers[i].allFinite()) return err("markers[" + std::to_string(i) + "]", "must be finite", format_vec(t.markers[i]));
  for (std::size_t i = 0; i < t.faults.size(); ++i)
    if (t.faults[i].empty() || t.faults[i].size() > kMaxFaultName) return err("faults[" + std::to_string(i) + "]", "must be 1 to 64 characters", std::to_string(t.faults[i].size()) + " characters");
  return std::nullopt;
}

Result<std::string> sized(std::string bytes) {
  if (bytes.size() > kMaxDatagram) return err("datagram", "must be at most 1472 bytes (one Ethernet frame)", std::to_string(bytes.size()) + " bytes");
  return bytes;
}

// ------------------------------------------------------------------ json -----------------------------

Result<Json> json_object(const std::string& bytes, const char* type) {
  if (bytes.size() > kMaxDatagram) return err("datagram", "must be at most 1472 bytes", std::to_string(bytes.size()) + " bytes");
  Result<Json> j = parse_json_text(bytes, "datagram");
  if (!j) return j.error();
  if (!j->is_object()) return err("datagram", "must be a JSON object", show(*j));
  if (!j->contains("type") || (*j)["type"] != type) return err("type", std::string("must be \"") + type + "\"", j->contains("type") ? show((*j)["type"]) : "nothing");
  return j;
}

Result<std::uint64_t> json_seq(const Json& j, const std::string& field) {
  if (!j.is_number_unsigned() && !(j.is_number_integer() && j.get<long long>() >= 0)) return err(field, "must be an integer from 0 to 2^53", show(j));
  const std::uint64_t v = j.get<std::uint64_t>();
  if (v >= static_cast<std::uint64_t>(kMaxSeq)) return err(field, "must be below 2^53", show(j));
  return v;
}

Result<std::vector<double>> json_numbers(const Json& j, const std::string& field, std::size_t max) {
  if (!j.is_array()) return err(field, "must be an array of numbers", show(j));
  if (j.size() > max) return err(field, "at most " + std::to_string(max) + " values", std::to_string(j.size()));
  std::vector<double> out;
  for (std::size_t i = 0; i < j.size(); ++i) {
    Result<double> x = read_number(j[i], field + "[" + std::to_string(i) + "]");
    if (!x) return x.error();
    out.push_back(*x);
  }
  return out;
}

}  // namespace

const char* mode_name(Mode m) {
  switch (m) {
    case Mode::idle: return "idle";
    case Mode::armed: return "armed";
    case Mode::run: return "run";
    case Mode::hold: return "hold";
    case Mode::vent: return "vent";
    case Mode::estop: return "estop";
  }
  return "idle";
}

std::optional<Mode> mode_from_name(const std::string& s) {
  for (Mode m : {Mode::idle, Mode::armed, Mode::run, Mode::hold, Mode::vent, Mode::estop})
    if (s == mode_name(m)) return m;
  return std::nullopt;
}

std::size_t f64_command_size(int channels) { return 8 * (kCommandHeader + channels); }
std::size_t f64_telemetry_size(int channels, int bend, int forces, int markers) { return 8 * (kTelemetryHeader + channels + bend + forces + 3 * markers); }

Result<std::string> encode(const Command& c, Codec codec) {
  if (auto e = check_command(c)) return *e;
  std::string out;
  if (codec == Codec::f64) {
    for (double v : {kMagic, double(kVersion), kKindCommand, double(c.seq), c.t, double(static_cast<int>(c.mode)), double(c.pressures.size())}) put(out, v);
    for (double p : c.pressures) put(out, p);
    return sized(out);
  }
  OrderedJson j;
  j["type"] = "command", j["seq"] = c.seq, j["t"] = c.t, j["mode"] = mode_name(c.mode), j["pressures"] = c.pressures;
  return sized(j.dump());
}

Result<std::string> encode(const Telemetry& t, Codec codec) {
  if (auto e = check_telemetry(t)) return *e;
  std::string out;
  if (codec == Codec::f64) {
    unsigned mask = 0;
    for (std::size_t i = 0; i < t.faults.size(); ++i) {
      std::size_t k = 0;
      while (k < kFaultNames.size() && kFaultNames[k] != t.faults[i]) ++k;
      if (k == kFaultNames.size()) return err("faults[" + std::to_string(i) + "]", "the f64 codec carries only watchdog, overpressure, sensor, estop, limit, vented", t.faults[i]);
      mask |= 1u << k;
    }
    const double bits = mask;
    for (double v : {kMagic, double(kVersion), kKindTelemetry, double(t.seq), t.t, double(t.ack), double(t.pressures.size()), double(t.bend.size()),
                     double(t.forces.size()), double(t.markers.size()), bits})
      put(out, v);
    for (const auto* v : {&t.pressures, &t.bend, &t.forces})
      for (double x : *v) put(out, x);
    for (const Vec3& m : t.markers)
      for (int k = 0; k < 3; ++k) put(out, m[k]);
    return sized(out);
  }
  OrderedJson j;
  j["type"] = "telemetry", j["seq"] = t.seq, j["t"] = t.t, j["ack"] = t.ack, j["pressures"] = t.pressures, j["bend"] = t.bend, j["forces"] = t.forces;
  OrderedJson m = OrderedJson::array();
  for (const Vec3& p : t.markers) m.push_back(vec_json(p));
  j["markers"] = m, j["faults"] = t.faults;
  return sized(j.dump());
}

Result<Command> decode_command(const std::string& bytes, Codec codec) {
  Command c;
  if (codec == Codec::f64) {
    Result<std::vector<double>> r = f64_values(bytes);
    if (!r) return r.error();
    const std::vector<double>& v = *r;
    if (v[2] != kKindCommand) return err("kind", "must be 1 (a command)", format_number(v[2]));
    if (v.size() < kCommandHeader) return err("datagram", "a command has at least 7 values", std::to_string(v.size()));
    Result<std::uint64_t> seq = seq_of(v[3], "seq");
    if (!seq) return seq.error();
    Result<int> mode = count_of(v[5], 5, "mode"), n = count_of(v[6], kMaxChannels, "channels");
    if (!mode) return mode.error();
    if (!n) return n.error();
    if (v.size() != kCommandHeader + static_cast<std::size_t>(*n))
      return err("datagram", "must be " + std::to_string(f64_command_size(*n)) + " bytes for " + std::to_string(*n) + " channels", std::to_string(bytes.size()) + " bytes");
    c.seq = *seq, c.t = v[4], c.mode = static_cast<Mode>(*mode);
    c.pressures.assign(v.begin() + kCommandHeader, v.end());
  } else {
    Result<Json> j = json_object(bytes, "command");
    if (!j) return j.error();
    if (auto e = check_fields(*j, "", {"type", "seq", "t", "mode", "pressures"}, {"type", "seq", "t", "mode", "pressures"})) return *e;
    Result<std::uint64_t> seq = json_seq((*j)["seq"], "seq");
    if (!seq) return seq.error();
    Result<double> t = read_number((*j)["t"], "t");
    if (!t) return t.error();
    const Json& m = (*j)["mode"];
    const std::optional<Mode> mode = m.is_string() ? mode_from_name(m.get<std::string>()) : std::nullopt;
    if (!mode) return err("mode", "must be one of idle, armed, run, hold, vent, estop", show(m));
    Result<std::vector<double>> p = json_numbers((*j)["pressures"], "pressures", kMaxChannels);
    if (!p) return p.error();
    c.seq = *seq, c.t = *t, c.mode = *mode, c.pressures = *p;
  }
  if (auto e = check_command(c)) return *e;
  return c;
}

Result<Telemetry> decode_telemetry(const std::string& bytes, Codec codec) {
  Telemetry t;
  if (codec == Codec::f64) {
    Result<std::vector<double>> r = f64_values(bytes);
    if (!r) return r.error();
    const std::vector<double>& v = *r;
    if (v[2] != kKindTelemetry) return err("kind", "must be 2 (telemetry)", format_number(v[2]));
    if (v.size() < kTelemetryHeader) return err("datagram", "telemetry has at least 11 values", std::to_string(v.size()));
    Result<std::uint64_t> seq = seq_of(v[3], "seq"), ack = seq_of(v[5], "ack");
    if (!seq) return seq.error();
    if (!ack) return ack.error();
    Result<int> np = count_of(v[6], kMaxChannels, "channels"), nb = count_of(v[7], kMaxSensors, "bend_count"),
                nf = count_of(v[8], kMaxSensors, "force_count"), nm = count_of(v[9], kMaxMarkers, "marker_count");
    for (const Result<int>* c : {&np, &nb, &nf, &nm})
      if (!*c) return c->error();
    const double bits = v[10];
    if (!std::isfinite(bits) || bits < 0 || bits >= std::ldexp(1.0, static_cast<int>(kFaultNames.size())) || bits != std::floor(bits))
      return err("faults", "must be a fault word from 0 to " + std::to_string((1 << kFaultNames.size()) - 1), format_number(bits));
    const std::size_t want = kTelemetryHeader + *np + *nb + *nf + 3 * static_cast<std::size_t>(*nm);
    if (v.size() != want)
      return err("datagram", "must be " + std::to_string(8 * want) + " bytes for its counts", std::to_string(bytes.size()) + " bytes");
    std::size_t k = kTelemetryHeader;
    const auto take = [&](int n) {
      std::vector<double> out(v.begin() + k, v.begin() + k + n);
      k += n;
      return out;
    };
    t.seq = *seq, t.t = v[4], t.ack = *ack;
    t.pressures = take(*np), t.bend = take(*nb), t.forces = take(*nf);
    for (int i = 0; i < *nm; ++i, k += 3) t.markers.emplace_back(v[k], v[k + 1], v[k + 2]);
    const long word = static_cast<long>(bits);
    for (std::size_t i = 0; i < kFaultNames.size(); ++i)
      if (word & (1L << i)) t.faults.push_back(kFaultNames[i]);
  } else {
    Result<Json> j = json_object(bytes, "telemetry");
    if (!j) return j.error();
    if (auto e = check_fields(*j, "", {"type", "seq", "t", "ack", "pressures", "bend", "forces", "markers", "faults"}, {"type", "seq", "t", "ack", "pressures"}))
      return *e;
    Result<std::uint64_t> seq = json_seq((*j)["seq"], "seq"), ack = json_seq((*j)["ack"], "ack");
    if (!seq) return seq.error();
    if (!ack) return ack.error();
    Result<double> time = read_number((*j)["t"], "t");
    if (!time) return time.error();
    Result<std::vector<double>> p = json_numbers((*j)["pressures"], "pressures", kMaxChannels);
    if (!p) return p.error();
    t.seq = *seq, t.ack = *ack, t.t = *time, t.pressures = *p;
    for (const auto& [field, out] : {std::pair{"bend", &t.bend}, {"forces", &t.forces}}) {
      if (!j->contains(field)) continue;
      Result<std::vector<double>> x = json_numbers((*j)[field], field, kMaxSensors);
      if (!x) return x.error();
      *out = *x;
    }
    if (j->contains("markers")) {
      const Json& m = (*j)["markers"];
      if (!m.is_array() || m.size() > kMaxMarkers) return err("markers", "must be an array of at most 16 [x, y, z]", show(m));
      Result<std::vector<Vec3>> pts = read_points(m, "markers");
      if (!pts) return pts.error();
      t.markers = *pts;
    }
    if (j->contains("faults")) {
      const Json& f = (*j)["faults"];
      if (!f.is_array() || f.size() > kMaxFaults) return err("faults", "must be an array of at most 16 strings", show(f));
      for (std::size_t i = 0; i < f.size(); ++i) {
        if (!f[i].is_string()) return err("faults[" + std::to_string(i) + "]", "must be a string", show(f[i]));
        t.faults.push_back(f[i].get<std::string>());
      }
    }
  }
  if (auto e = check_telemetry(t)) return *e;
  return t;
}

}  // namespace ph::bridge
