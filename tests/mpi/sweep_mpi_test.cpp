// `mpirun -n N keelson sweep` (docs/scaling.md): the cases of the 8-case sweep of
// tests/support/sweep_specs.hpp spread over 2 and 3 processes write the bytes the serial run
// writes, with every case computed by the process the printed computed_by says (the worker
// ranks, when rank 0 only hands out); a journal of an interrupted run is resumed by an MPI run;
// a worker that refuses its spec, or reads another one, or whose refusal names a file that is not
// UTF-8, stops the sweep with exit 2 and nothing written; a launcher Open MPI does not speak is
// refused. Cost: 6 mpirun starts, 1 singleton and 2 serial sweeps, about 15 s on the loaded
// 2-core machine (ctest -L mpi: 14 s of CPU).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cli/cli_runner.hpp"
#include "keelson/studies/sweep_study.hpp"
#include "support/scratch_dir.hpp"
#include "support/sweep_specs.hpp"

namespace {

namespace fs = std::filesystem;
using keelson::testing::run_cli;
using keelson::testing::run_shell;
using keelson::testing::slurp;

// The environment of a process that initialises MPI: under scripts/sanitize.sh, LeakSanitizer
// off (Open MPI's own allocations at MPI_Finalize, ~116 KB a rank, most in no module a
// suppression could name, would end each rank with exit 99); the leak check stays on for the
// serial runs and the in-process tests.
constexpr const char* kMpiEnv = "ASAN_OPTIONS=\"${ASAN_OPTIONS}:detect_leaks=0\" ";

// Open MPI refuses to start as root (a container's user) without both variables; a job that
// hangs is aborted after 120 s rather than at the ctest limit.
std::string mpirun(const std::string& args) {
  return std::string(kMpiEnv) + "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 " +
         KEELSON_MPIEXEC + " -x ASAN_OPTIONS --oversubscribe --timeout 120 " + args;
}

class SweepMpi : public keelson::testing::ScratchDirTest {
 protected:
  void SetUp() override {
    ScratchDirTest::SetUp();
    write("short.yaml", keelson::testing::kSweepScenario);
    write("design.yaml", keelson::testing::sweep_design_spec());
    spec_ = write("sweep.yaml", keelson::testing::kSweepSpec);
  }
  std::string out(const std::string& name) const { return (dir_ / name).string(); }
  // `processes` processes; the printed result.
  nlohmann::json run_mpi(int processes, const std::string& args) const {
    const auto r = run_shell(mpirun("-n " + std::to_string(processes) + " " + KEELSON_CLI +
                                    " sweep " + spec_ + " --json " + args));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return nlohmann::json::parse(r.out);  // one object: only rank 0 prints
  }
  // The output folder `name` holds what the serial run writes, and its journal is gone.
  void expect_serial_bytes(const std::string& name) const {
    if (!fs::exists(dir_ / "serial")) {
      const auto serial = run_cli("sweep " + spec_ + " --out " + out("serial"));
      ASSERT_EQ(serial.exit_code, 0) << serial.err;
    }
    EXPECT_TRUE(fs::exists(dir_ / name / ".keelson-output.json"));
    for (const char* file : {"summary.json", "cases.csv", "table.md"})
      EXPECT_EQ(slurp(dir_ / name / file), slurp(dir_ / "serial" / file)) << name << "/" << file;
    EXPECT_FALSE(fs::exists(dir_ / ("." + name + ".keelson-sweep-journal")));
  }
  std::string spec_;
};

TEST_F(SweepMpi, TwoAndThreeProcessesWriteTheSerialBytes) {
  // Rank 0 computes on its thread beside rank 1; the first case goes to rank 1 (it asked first).
  const nlohmann::json two = run_mpi(2, "--out " + out("two"));
  ASSERT_EQ(two["computed_by"].size(), 2u) << two.dump();
  EXPECT_EQ(two["computed_by"][0].get<int>() + two["computed_by"][1].get<int>(), 8);
  EXPECT_GE(two["computed_by"][1].get<int>(), 1);
  expect_serial_bytes("two");
  // Rank 0 only hands out: the two workers, each handed a case as it greeted, compute all 8.
  const nlohmann::json three = run_mpi(3, "--threads 0 --out " + out("three"));
  ASSERT_EQ(three["computed_by"].size(), 3u) << three.dump();
  EXPECT_EQ(three["computed_by"][0], 0);
  EXPECT_GE(three["computed_by"][1].get<int>(), 1);
  EXPECT_GE(three["computed_by"][2].get<int>(), 1);
  EXPECT_EQ(three["computed_by"][1].get<int>() + three["computed_by"][2].get<int>(), 8);
  expect_serial_bytes("three");
}

// The journal of a run cancelled after 3 cases (as a killed run leaves it: whole records only,
// tests/studies/sweep_spec_test.cpp), then `mpirun -n 2 ... --resume`: the other 5 on rank 1.
TEST_F(SweepMpi, AnMpiRunResumesTheJournalOfAnInterruptedRun) {
  const keelson::studies::SweepStudy study(spec_);
  keelson::studies::SweepRunOptions o;
  o.journal = keelson::studies::sweep_journal_folder(out("resumed"));
  int reported = 0;
  keelson::studies::Progress stop_after_3;
  stop_after_3.report = [&](const keelson::studies::ProgressReport& r) {
    reported += r.stage.rfind("case ", 0) == 0 ? 1 : 0;
  };
  stop_after_3.cancelled = [&] { return reported >= 3; };
  EXPECT_THROW(study.run(o, stop_after_3), keelson::studies::Cancelled);
  const nlohmann::json r = run_mpi(2, "--threads 0 --resume --out " + out("resumed"));
  EXPECT_EQ(r["resumed"], 3);
  EXPECT_EQ(r["computed"], 5);
  EXPECT_EQ(r["computed_by"], nlohmann::json::array({0, 5}));
  expect_serial_bytes("resumed");
}

// MPMD: rank 1 runs the command on another spec file. Rank 0 reports the worker's error (exit 2)
// before anything is written: no output folder, no journal.
TEST_F(SweepMpi, AWorkerThatRefusesItsSpecOrReadsAnotherStopsTheSweep) {
  const std::string bad = write("bad.yaml", "design: design.yaml\nworst: x\n");
  const std::string other = write("other.yaml", std::string(keelson::testing::kSweepSpec) + "#\n");
  for (const auto& [worker_spec, message] :
       {std::pair<std::string, std::string>{bad, "process 1 of the MPI job: " + bad + ":2: worst"},
        {other, "process 1 of the MPI job read another sweep spec"}}) {
    const std::string rank0 = "-n 1 " + std::string(KEELSON_CLI) + " sweep " + spec_;
    const std::string rank1 = "-n 1 " + std::string(KEELSON_CLI) + " sweep " + worker_spec;
    const auto r = run_shell(
        mpirun(rank0 + " --out " + out("none") + " : " + rank1 + " --out " + out("none")));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "none"));
    EXPECT_FALSE(fs::exists(dir_ / ".none.keelson-sweep-journal"));
  }
}

// A worker whose refusal names a file that is not UTF-8 (a JSON text cannot hold the byte) still
// reaches rank 0, which reports it with exit 2; it hung the job until mpirun's --timeout before.
TEST_F(SweepMpi, AWorkerRefusalNamingANonUtf8FileReachesRankZero) {
  const std::string missing = (dir_ / "no\xffspec.yaml").string();
  const std::string rank0 = "-n 1 " + std::string(KEELSON_CLI) + " sweep " + spec_;
  const std::string rank1 = "-n 1 " + std::string(KEELSON_CLI) + " sweep '" + missing + "'";
  const auto r =
      run_shell(mpirun(rank0 + " --out " + out("u8") + " : " + rank1 + " --out " + out("u8")));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("process 1 of the MPI job: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no\xef\xbf\xbdspec.yaml"), std::string::npos) << r.err;  // U+FFFD
  EXPECT_FALSE(fs::exists(dir_ / "u8"));
}

// A launcher Open MPI does not speak (PMI-1/2 variables of MPICH's hydra or srun --mpi=pmi2):
// Open MPI starts this process alone, as rank 0 of 1, and it would run the whole sweep.
TEST_F(SweepMpi, ALauncherOpenMpiDoesNotSpeakIsRefused) {
  const auto r = run_shell(std::string(kMpiEnv) + "PMI_RANK=1 PMI_SIZE=2 " + KEELSON_CLI +
                           " sweep " + spec_ + " --out " + out("pmi"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("the launcher says PMI_SIZE=2, PMI_RANK=1, but MPI started this process "
                       "as 0 of 1"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "pmi"));
}

}  // namespace
