// The Otter's loops on generalised forces as controller files (docs/export.md, "Force virtual
// inputs"): the committed headers are what the exporter writes, the allocation header compiles
// at the strict flags in float and double, and every field of a force allocation that is wrong
// is refused by name. The oracles of the generated allocation (the library's ForceAllocation, the
// closed form, the closed loop) are in tests/studies/force_export_test.cpp, which links the
// studies. Cost: about 2 s (one compilation of the allocation header).
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "export/compile_helpers.hpp"
#include "keelson/common/error.hpp"
#include "keelson/export/export.hpp"
#include "support/scratch_dir.hpp"

namespace keelson::exporting {
namespace {

using nlohmann::json;
using testing::kExportDir;

json force_file(const std::string& loop) {
  std::ifstream in(kExportDir + "otter_force_lqr_" + loop + "_controller.json");
  return json::parse(in);
}

std::string committed(const std::string& ns) {
  std::ifstream in(kExportDir + "generated/" + ns + ".hpp");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(OtterForceLoops, CommittedHeadersAreWhatTheExporterWrites) {
  for (const char* loop : {"heading", "speed"}) {
    ExportOptions o;
    o.name_space = std::string("otter_force_lqr_") + loop;
    const ExportResult r = export_controller(force_file(loop), loop, o);
    EXPECT_EQ(committed(o.name_space), r.files[0].content)
        << "regenerate: keelson export tests/export/" << o.name_space
        << "_controller.json --namespace " << o.name_space;
  }
  ExportOptions o;
  o.name_space = "otter_force_allocation";
  EXPECT_EQ(
      committed(o.name_space),
      export_allocation({{force_file("heading"), "h"}, {force_file("speed"), "s"}}, o).content)
      << "regenerate: keelson export tests/export/otter_force_lqr_{heading,speed}_controller.json "
         "--allocation --namespace otter_force_allocation";
}

// -Wall -Wextra -Werror -pedantic -Wconversion -Wdouble-promotion, -fno-exceptions -fno-rtti:
// the headers (QP and pseudo-inverse) alone, instantiated in float and in double.
class OtterForceCompile : public keelson::testing::ScratchDirTest {};

TEST_F(OtterForceCompile, AllocationHeaderCompilesStrictlyInFloatAndDouble) {
  for (const char* h : {"otter_force_allocation.hpp", "otter_force_pinv_allocation.hpp"})
    std::filesystem::copy_file(kExportDir + "generated/" + h, dir_ / h);
  write("main.cpp", R"(#include "otter_force_allocation.hpp"
#include "otter_force_pinv_allocation.hpp"
int main() {
  otter_force_allocation::Allocation<float> f;
  otter_force_allocation::Allocation<double> d;
  std::array<float, 2> uf = otter_force_allocation::Allocation<float>::kActuatorTrim;
  std::array<double, 2> ud = otter_force_allocation::Allocation<>::kActuatorTrim;
  otter_force_pinv_allocation::Allocation<float> pf;
  otter_force_pinv_allocation::Allocation<double> pd;
  const unsigned s = f.allocate({{1.0F, 2.0F}}, uf) | d.allocate({{1.0, 2.0}}, ud) |
                     pf.allocate({{1.0F, 2.0F}}, uf) | pd.allocate({{1.0, 2.0}}, ud);
  return s == 0u && uf[0] > 11.0F && ud[0] > 11.0 ? 0 : 1;
}
)");
  const auto r = keelson::testing::compile("g++", dir_ / "main.cpp", dir_ / "main");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(keelson::testing::run_command((dir_ / "main").string()).exit_code, 0);
}

void expect_refused(const json& a, const json& b, const std::string& needle) {
  ExportOptions o;
  o.name_space = "alloc";
  try {
    export_allocation({{a, "h.json"}, {b, "s.json"}}, o);
    ADD_FAILURE() << needle << ": accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

// A change of the speed loop's allocation block, refused with `needle`.
void expect_field_refused(const std::function<void(json&)>& change, const std::string& needle) {
  json s = force_file("speed");
  change(s["operating_point"]["allocation"]);
  expect_refused(force_file("heading"), s, needle);
}

TEST(OtterForceLoops, BadForceAllocationsAreRefusedByName) {
  const std::string at = "s.json: operating_point.allocation";
  expect_field_refused([](json& a) { a["method"] = "magic"; },
                       at + ".method 'magic' is not qp or pseudo_inverse");
  expect_field_refused([](json& a) { a.erase("sample_time"); }, at + ".sample_time missing");
  expect_field_refused([](json& a) { a["sample_time"] = 0; }, at + ".sample_time = 0 must be > 0");
  expect_field_refused([](json& a) { a["forces"][1]["name"] = "N m"; },
                       at + ".forces[1].name 'N m' must be a plain name");
  expect_field_refused([](json& a) { a["forces"][1]["force"] = "Q"; },
                       at + ".forces[1].force 'Q' is not one of X Y Z K M N");
  expect_field_refused([](json& a) { a["forces"][1]["force"] = "X"; },
                       at + ".forces[1]: the force N (X) is listed twice");
  expect_field_refused([](json& a) { a["forces"][0]["priority"] = -1; },
                       at + ".forces[0].priority = -1 must be > 0");
  expect_field_refused([](json& a) { a["forces"][0]["gain"] = 1; },
                       at + ".forces[0]: unknown field 'gain'");
  expect_field_refused([](json& a) { a["actuators"][0]["max"] = nullptr; },
                       at + ".actuators[0].max must be a finite number");
  expect_field_refused([](json& a) { a["actuators"][1]["weight"] = 0; },
                       at + ".actuators[1].weight = 0 must be > 0");
  expect_field_refused([](json& a) { a["actuators"][1]["rate_limit"] = "fast"; },
                       at + ".actuators[1].rate_limit must be a finite number");
  expect_field_refused([](json& a) { a["actuators"][0]["thrust"]["model"] = "magic"; },
                       at + ".actuators[0].thrust.model 'magic' is not bilinear or kt_table");
  expect_field_refused([](json& a) { a["actuators"][0]["thrust"]["model"] = "kt_table"; },
                       at + ".actuators[0].thrust.T_nn must be null: a kt_table law has no");
  // Every key required (null allowed where it means none): no silent default.
  expect_field_refused([](json& a) { a["actuators"][1].erase("weight"); },
                       at + ".actuators[1].weight missing");
  expect_field_refused([](json& a) { a["actuators"][1].erase("rate_limit"); },
                       at + ".actuators[1].rate_limit missing (null: none)");
  expect_field_refused([](json& a) { a["actuators"][1].erase("thrust"); },
                       at + ".actuators[1].thrust missing (null: allocated in its own unit)");
  expect_field_refused([](json& a) { a["actuators"][0]["thrust"].erase("T_nn_astern"); },
                       at + ".actuators[0].thrust.T_nn_astern missing");
  expect_field_refused([](json& a) { a["actuators"][0]["weight"] = nullptr; },
                       at + ".actuators[0].weight must be a finite number");
  expect_field_refused([](json& a) { a["actuators"][0]["thrust"].erase("T_nn"); },
                       at + ".actuators[0].thrust.T_nn missing");
  expect_field_refused([](json& a) { a["actuators"][0]["thrust"]["T_nn"] = 0; },
                       at + ".actuators[0].thrust.T_nn = 0 must be > 0");
  expect_field_refused([](json& a) { a["effectiveness"].erase(1); },
                       at + ".effectiveness must have one row per force (2)");
  expect_field_refused([](json& a) { a["effectiveness"][0] = json::array({1}); },
                       at + ".effectiveness[0] must have one number per actuator (2)");
  expect_field_refused([](json& a) { a["effectiveness"][1][0] = "x"; },
                       at + ".effectiveness[1][0] must be a finite number");
  expect_field_refused([](json& a) { a["forces"][0]["name"] = "Surge"; },
                       at + ": the command X is not one of the forces");
  expect_field_refused([](json& a) { a["forces"][0]["force"] = "K"; },
                       at + ": the command X is in [N], the force's unit is N m");
  expect_field_refused([](json& a) { a["actuators"][0]["trim"] = 11.6; },
                       "s.json: operating_point.allocation differs from h.json's");
  // Consistent in both files but not generated: a K_T-table propeller.
  json h = force_file("heading"), s = force_file("speed");
  for (json* f : {&h, &s}) {
    json& t = (*f)["operating_point"]["allocation"]["actuators"][1]["thrust"];
    t["model"] = "kt_table";
    t["T_nn"] = t["T_nn_astern"] = t["T_nVa"] = nullptr;
  }
  expect_refused(h, s,
                 "h.json: operating_point.allocation: actuators[1] (n2): a K_T-table propeller");
  // A force command without limits: the header clamps each command to its loop's limits.
  json unlimited = force_file("speed");
  unlimited["u_max"] = json::array({nullptr});
  unlimited["operating_point"]["outputs"][0]["max"] = nullptr;
  expect_refused(force_file("heading"), unlimited,
                 "h.json: operating_point.allocation: the command X has no finite limits");
  expect_refused(force_file("heading"), force_file("heading"),
                 "s.json: the command N is also the command of h.json");
  // A loop on linear virtual inputs beside one on forces, either way round.
  std::ifstream in(kExportDir + "otter_lqr_speed_controller.json");
  const json linear = json::parse(in);
  expect_refused(force_file("heading"), linear,
                 "s.json: operating_point.allocation is linear (columns) while h.json's "
                 "allocates forces");
  expect_refused(linear, force_file("speed"),
                 "s.json: operating_point.allocation allocates forces while h.json's is linear");
}

}  // namespace
}  // namespace keelson::exporting
