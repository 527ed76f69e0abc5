// keelson sweep: the command writes summary.json, cases.csv and table.md through the output
// folder (its marker), byte-identical for 1 and 2 threads; the worst case's command reruns that
// case and gives the metrics cases.csv has for it; the journal beside DIR is removed after
// success, refused when it is of another spec, and bad input exits 2. Cost: about 3 s.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cli/cli_runner.hpp"
#include "support/scratch_dir.hpp"
#include "support/sweep_specs.hpp"

namespace {

namespace fs = std::filesystem;
using keelson::testing::run_cli;
using keelson::testing::slurp;

// Pipes that are not escaped as \|.
size_t cells(const std::string& row) {
  size_t n = 0;
  for (size_t i = 0; i < row.size(); ++i) n += row[i] == '|' && (i == 0 || row[i - 1] != '\\');
  return n;
}

class SweepCli : public keelson::testing::ScratchDirTest {
 protected:
  void SetUp() override {
    ScratchDirTest::SetUp();
    write("short.yaml", keelson::testing::kSweepScenario);
    write("design.yaml", keelson::testing::sweep_design_spec());
    spec_ = write("sweep.yaml", keelson::testing::kSweepSpec);
  }
  std::string out(const std::string& name) const { return (dir_ / name).string(); }
  std::string spec_;
};

TEST_F(SweepCli, OneAndTwoThreadsWriteTheSameBytesAndTheWorstCaseReproduces) {
  const auto one = run_cli("sweep " + spec_ + " --out " + out("one") + " --json");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const auto two = run_cli("sweep " + spec_ + " --out " + out("two") + " --threads 2");
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_TRUE(fs::exists(dir_ / "one" / ".keelson-output.json"));  // (it names its pid)
  for (const char* file : {"summary.json", "cases.csv", "table.md"}) {
    ASSERT_TRUE(fs::exists(dir_ / "one" / file)) << file;
    EXPECT_EQ(slurp(dir_ / "one" / file), slurp(dir_ / "two" / file)) << file;
  }
  EXPECT_FALSE(fs::exists(dir_ / ".one.keelson-sweep-journal"));  // removed once published
  // Valid Markdown: every row of a table has its header's cells.
  std::istringstream table(slurp(dir_ / "one" / "table.md"));
  size_t header = 0;
  for (std::string line; std::getline(table, line);) {
    if (line.empty() || line[0] != '|') {
      header = 0;
      continue;
    }
    if (header == 0) header = cells(line);
    EXPECT_EQ(cells(line), header) << line;
  }
  // The worst case of psi's max |e| by its own command, in the scratch folder.
  const nlohmann::json summary = nlohmann::json::parse(one.out);
  const nlohmann::json& worst = summary["requirements"][1]["worst"][0];
  const std::uint64_t k = worst["case"];
  std::string command = worst["command"];
  ASSERT_EQ(command.rfind("keelson ", 0), 0u);
  const fs::path cwd = fs::current_path();
  fs::current_path(dir_);  // --out case-K is relative
  const auto rerun = run_cli(command.substr(8) + " --json");
  fs::current_path(cwd);
  ASSERT_EQ(rerun.exit_code, 0) << rerun.err;
  const nlohmann::json record = nlohmann::json::parse(rerun.out);
  EXPECT_EQ(record["case"], k);
  EXPECT_EQ(record["runs"][0]["tracking"][1]["max_abs_error"].get<double>(),
            worst["value"].get<double>());
  const fs::path case_dir = dir_ / ("case-" + std::to_string(k));
  EXPECT_TRUE(fs::exists(case_dir / "runs" / "lqr-short.csv"));
  const std::string csv = slurp(case_dir / "runs" / "lqr-short.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')).find("ref_psi") != std::string::npos, true);
}

// Without mpirun there are no other processes for rank 0 to hand the cases to (any build).
TEST_F(SweepCli, NoThreadsWithoutMpirunIsBadInput) {
  const auto r = run_cli("sweep " + spec_ + " --threads 0 --out " + out("zero"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("mpirun -n 2 or more"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "zero"));
}

TEST_F(SweepCli, AJournalOfAnotherSpecAndBadInputExitTwo) {
  const fs::path journal = dir_ / ".three.keelson-sweep-journal";
  fs::create_directories(journal);
  std::ofstream(journal / "journal.json") << R"({"cases":8,"spec_hash":"0000000000000000"})"
                                          << "\n";
  auto r = run_cli("sweep " + spec_ + " --out " + out("three"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--resume"), std::string::npos) << r.err;
  r = run_cli("sweep " + spec_ + " --out " + out("three") + " --resume");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("another sweep spec"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "three"));
  r = run_cli("sweep " + spec_ + " --case 8 --out " + out("four"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("cases 0 .. 7"), std::string::npos) << r.err;
  r = run_cli("sweep " + write("bad.yaml", "design: design.yaml\nworst: x\n") + " --out " +
              out("five"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.yaml:2: worst"), std::string::npos) << r.err;
}

}  // namespace
