// libFuzzer target (make fuzz): the telemetry decoder, checked as in fuzz_checks.hpp.
#include <cstddef>
#include <cstdint>

#include "tests/fuzz/fuzz_checks.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ph::fuzz::check_telemetry(std::string(reinterpret_cast<const char*>(data), size));
  return 0;
}
