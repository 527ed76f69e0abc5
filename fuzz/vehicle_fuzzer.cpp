// Vehicle YAML (modeling/vehicle.hpp): parse, then write the canonical form and parse it again,
// which must succeed (vehicle_to_yaml of an accepted vehicle is an accepted file).
#include <optional>

#include "fuzz_input.hpp"
#include "keelson/modeling/vehicle.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace keelson;
  std::optional<modeling::Vehicle> v;
  fuzz::expect_clean([&] { v = modeling::parse_vehicle(fuzz::text_of(data, size), "fuzz.yaml"); });
  // Outside expect_clean: an accepted vehicle whose canonical form is rejected is a finding.
  if (v) modeling::parse_vehicle(modeling::vehicle_to_yaml(*v), "fuzz.yaml (canonical)");
  return 0;
}
