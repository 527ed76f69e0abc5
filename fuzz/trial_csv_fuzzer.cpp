// Trial and towing-tank tables (identification/data.hpp) and the preprocessing a spec applies to
// them (identification/preprocess.hpp). The first input byte picks one of the descriptions below
// (the forms the committed specs use); the rest is the file text.
#include <array>
#include <cmath>

#include "fuzz_input.hpp"
#include "keelson/identification/data.hpp"
#include "keelson/identification/preprocess.hpp"

namespace {

using keelson::identification::ColumnDescription;
using keelson::identification::DataDescription;
using keelson::identification::Normalisation;

// A free-running trial with a header: t, x, y, psi [deg], delta_r [deg], n [rps].
DataDescription trial_with_header(const std::string& delimiter) {
  DataDescription d;
  d.delimiter = delimiter;
  d.time = "t";
  d.columns = {{.signal = "t", .column = "t"},
               {.signal = "x", .column = "x"},
               {.signal = "y", .column = "y"},
               {.signal = "psi", .column = "psi", .unit = "deg"},
               {.signal = "delta_r", .column = "delta_r", .unit = "deg", .scale = -1.0},
               {.signal = "n", .column = "n", .unit = "rps"}};
  return d;
}

// The HSVA zig-zag layout (identification/specs/kvlcc2-zigzag.yaml): no header, columns by index.
DataDescription trial_by_index() {
  DataDescription d;
  d.delimiter = "whitespace";
  d.header = false;
  d.skip_lines = 2;
  d.time = "t";
  d.columns = {{.signal = "t", .index = 1},
               {.signal = "x", .index = 2},
               {.signal = "y", .index = 3},
               {.signal = "psi", .index = 4, .unit = "deg"},
               {.signal = "delta_r", .index = 5, .unit = "deg"}};
  return d;
}

// A captive (PMM) table with a test-type selection and primed forces
// (identification/specs/kvlcc2-captive.yaml).
DataDescription captive() {
  DataDescription d;
  d.select_column = "test type";
  d.select_value = "drift angle";
  d.reference_length = 7.0;
  d.rho = 1000.0;
  d.columns = {{.signal = "U", .column = "U"},
               {.signal = "beta", .column = "beta", .unit = "deg"},
               {.signal = "v", .column = "v'", .normalisation = Normalisation::kVelocityPrimed},
               {.signal = "r", .column = "r'", .normalisation = Normalisation::kRatePrimed},
               {.signal = "Y", .column = "Y'", .normalisation = Normalisation::kForcePrimed},
               {.signal = "N", .column = "N'", .normalisation = Normalisation::kMomentPrimed}};
  return d;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace keelson;
  using namespace keelson::identification;
  static const std::array<DataDescription, 4> descriptions = {
      trial_with_header(","), trial_with_header(";"), trial_by_index(), captive()};
  if (size == 0) return 0;
  const DataDescription& d = descriptions[data[0] % descriptions.size()];
  fuzz::expect_clean([&] {
    Table t = parse_table(fuzz::text_of(data + 1, size - 1), d, "fuzz.csv");
    if (d.time.empty()) return;
    // Records up to 1e5 resampled samples: a 4 kB input can span 5e6 s, whose 1e7 samples (the
    // limit resample() enforces, tested in tests/identification) take longer than the time-out
    // under ASan without being a defect.
    const Eigen::VectorXd time = t.signal(d.time);
    if (time.size() > 1 && !(std::fabs(time[time.size() - 1] - time[0]) <= 0.5e5)) return;
    // What kvlcc2-zigzag.yaml asks for: resample, body velocities from the track, trim.
    t = resample(t, d.time, 0.5);
    add_body_velocities(t, d.time, 3.0, Eigen::Vector2d(0.5, 0.0));
    trim_start(t, d.time, 3.0);
  });
  return 0;
}
