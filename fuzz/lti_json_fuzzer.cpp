// State-space / transfer-function JSON (linearize/lti_json.hpp): JSON text to a validated model,
// once as a plant and once as a two-channel weight (the repetition path of lti_from_json).
#include "fuzz_input.hpp"
#include "keelson/common/json_file.hpp"
#include "keelson/linearize/lti_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace keelson;
  fuzz::expect_clean([&] {
    const nlohmann::json j = parse_json_text(fuzz::text_of(data, size), "fuzz.json");
    fuzz::expect_clean([&] { lti::lti_from_json(j, "fuzz.json"); });
    lti::lti_from_json(j, "fuzz.json", 2);
  });
  return 0;
}
