#pragma once
// The rig protocol (docs/bridge-protocol.md): commands from the console to the rig, telemetry back,
// one UDP datagram each, in one of two codecs:
//   json  one JSON object per datagram;
//   f64   the same content as little-endian float64 values, header included, so a Simulink/dSPACE
//         UDP block can unpack it as one double vector (Byte Unpack, alignment 1).
// Pure: bytes in, values out. Decoding never trusts a count or a length it has not checked, and every
// refusal says which field, which value and why.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/quaternion.hpp"
#include "core/result.hpp"

namespace ph::bridge {

constexpr std::size_t kMaxDatagram = 1472;  // one Ethernet frame: 1500 - 20 (IPv4) - 8 (UDP)
constexpr int kVersion = 1;
// The f64 codec's first value. 'PHST' read as a big-endian integer; its byte-swapped double is not
// the magic, so a receiver detects a swapped link from it.
constexpr double kMagic = 1346917204.0;
constexpr int kMaxChannels = 16;   // pressures per command / telemetry
constexpr int kMaxSensors = 16;    // bend sensors, force sensors
constexpr int kMaxMarkers = 16;

// The console's mode, sent in every command; the rig acts on it (docs/bridge-protocol.md, "Modes").
enum class Mode { idle = 0, armed = 1, run = 2, hold = 3, vent = 4, estop = 5 };
const char* mode_name(Mode m);
std::optional<Mode> mode_from_name(const std::string& s);

enum class Codec { json, f64 };

struct Command {
  std::uint64_t seq = 0;           // strictly increasing per console session
  double t = 0.0;                  // the console's time of sending (s)
  Mode mode = Mode::idle;
  std::vector<double> pressures;   // gauge pressure set-points per channel (Pa)
};

struct Telemetry {
  std::uint64_t seq = 0;           // strictly increasing per rig session
  double t = 0.0;                  // the rig's time of the sample (s)
  std::uint64_t ack = 0;           // the last command seq the rig accepted (0: none yet)
  std::vector<double> pressures;   // measured per channel (Pa)
  std::vector<double> bend;        // bend sensors (rad)
  std::vector<double> forces;      // force sensors (N)
  std::vector<Vec3> markers;       // motion-capture markers in the base frame (m)
  std::vector<std::string> faults; // the rig's active faults (kFaultNames in f64)
};

// The faults the f64 codec can carry, as bits of its fault word (bit i = kFaultNames[i]); json carries
// any string (at most 16 of 64 characters), f64 refuses a name outside this list when encoding.
extern const std::vector<std::string> kFaultNames;  // "watchdog", "overpressure", "sensor", "estop", "limit", "vented"

// Encoding refuses what the other side would refuse: counts over the maxima, a datagram over
// kMaxDatagram, a non-finite number.
Result<std::string> encode(const Command& c, Codec codec);
Result<std::string> encode(const Telemetry& t, Codec codec);

// Decoding: the codec is told (a link speaks one), and for f64 the byte order is detected from the
// magic. Errors name the field ("pressures[2]: must be finite, got nan").
Result<Command> decode_command(const std::string& bytes, Codec codec);
Result<Telemetry> decode_telemetry(const std::string& bytes, Codec codec);

// The f64 frame sizes, for rig builders sizing their receive blocks (bytes).
std::size_t f64_command_size(int channels);
std::size_t f64_telemetry_size(int channels, int bend, int forces, int markers);

}  // namespace ph::bridge
