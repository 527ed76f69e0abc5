// Controller JSON read by `keelson export` (export/export.hpp): state-space, "type":"pid" and
// "type":"mpc" files through the whole export, header and self-test included (the self-test
// simulation is where a half-checked controller would fail). A continuous controller is
// discretised at 0.1 s; the self-test is the shortest the exporter accepts, to keep runs fast.
#include "fuzz_input.hpp"
#include "keelson/common/json_file.hpp"
#include "keelson/export/export.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace keelson;
  exporting::ExportOptions options;
  options.discretisation.Ts = 0.1;
  options.selftest_samples = 10;
  fuzz::expect_clean([&] {
    const nlohmann::json j = parse_json_text(fuzz::text_of(data, size), "fuzz.json");
    exporting::export_controller(j, "fuzz.json", options);
  });
  return 0;
}
