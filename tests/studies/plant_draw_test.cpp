// A vehicle plant drawn from the vehicle's uncertainty section (plant `draw:`, studies/
// spec_file.hpp), e.g. one model of a multi-model PID tuning: the drawn plant equals the plant of
// a vehicle FILE whose coefficient holds the drawn value (the vehicle reader's route, not the
// sampler's), and differs from the nominal one; a rejected draw names its reason.
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "keelson/common/error.hpp"
#include "keelson/modeling/vehicle.hpp"
#include "keelson/studies/spec_file.hpp"
#include "keelson/studies/vehicle_sampler.hpp"
#include "support/scratch_dir.hpp"

namespace {

class PlantDraw : public keelson::testing::ScratchDirTest {
 protected:
  // The built-in REMUS 100 file with `line` replaced by `with`, plus `extra` at the end.
  std::string remus(const std::string& name, const std::string& line, const std::string& with,
                    const std::string& extra) {
    std::ifstream in(std::string(KEELSON_SOURCE_DIR) + "/modeling/vehicles/remus100.yaml");
    std::stringstream text;
    text << in.rdbuf();
    std::string s = text.str();
    if (!line.empty()) s.replace(s.find(line), line.size(), with);
    return write(name, s + extra);
  }
  keelson::lti::StateSpace plant(const std::string& node) {
    const keelson::studies::SpecFile spec(write("s.yaml", "plant: " + node + "\n"));
    return keelson::studies::read_plant(spec, spec.root()["plant"]).model;
  }
};

constexpr const char* kNuv = "Nuv: {value: -24.0, term: \"u*v\"}";
constexpr const char* kUncertainty = "uncertainty:\n  standard_deviation: {Nuv: 4.0}\n";

TEST_F(PlantDraw, DrawnPlantIsThePlantOfTheDrawnVehicleFile) {
  const std::string path = remus("v.yaml", "", "", kUncertainty);
  const keelson::studies::VehicleSampler sampler(
      keelson::modeling::load_vehicle(path), {.seed = 7, .use_uncertainty = true, .ranges = {}});
  const keelson::studies::ParameterDraw d = sampler.draw(2);
  ASSERT_TRUE(d.accepted());
  std::ostringstream drawn;
  drawn.precision(17);
  drawn << "Nuv: {value: " << d.values(0) << ", term: \"u*v\"}";
  remus("w.yaml", kNuv, drawn.str(), "");
  const auto node = [](const std::string& file, const std::string& extra) {
    return "{vehicle: " + file + ", speed: 1.5, subsystem: steering" + extra + "}";
  };
  const keelson::lti::StateSpace a = plant(node("v.yaml", ", draw: {index: 2, seed: 7}"));
  const keelson::lti::StateSpace b = plant(node("w.yaml", ""));
  const keelson::lti::StateSpace nominal = plant(node("v.yaml", ""));
  EXPECT_LT((a.A - b.A).norm(), 1e-9 * b.A.norm());
  EXPECT_LT((a.B - b.B).norm(), 1e-9 * b.B.norm());
  EXPECT_GT((a.A - nominal.A).norm(), 1e-3 * nominal.A.norm());  // the draw moved Nuv
}

TEST_F(PlantDraw, RejectedDrawsAndBadKeysNameTheField) {
  remus("v.yaml", "", "",
        std::string(kUncertainty) + "  bounds: {Nuv: {min: -24.0001, max: -23.9999}}\n");
  const std::pair<std::string, std::string> cases[] = {
      {"draw: {index: 0}", "rejected (bounds.Nuv)"},
      {"draw: {seed: 1}", "plant.draw.index"},
      {"draw: {index: 0, sample: 1}", "sample"}};
  for (const auto& [draw, fragment] : cases) {
    try {
      plant("{vehicle: v.yaml, speed: 1.5, subsystem: steering, " + draw + "}");
      ADD_FAILURE() << "accepted: " << draw;
    } catch (const keelson::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  }
  // A vehicle without an uncertainty section has nothing to draw.
  remus("n.yaml", "", "", "");
  EXPECT_THROW(plant("{vehicle: n.yaml, speed: 1.5, draw: {index: 0}}"), keelson::InputError);
}

}  // namespace
