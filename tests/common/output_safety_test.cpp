// Output safety (issue #20): atomic files never follow a planted link or replace a device, names
// from specs never leave the output folder, and an output folder is replaced only when keelson's
// marker proves it wrote all of it, whole or not at all. A full disk is a file-size limit
// (RLIMIT_FSIZE with SIGXFSZ ignored: write() fails with EFBIG), which needs no root and no mount.
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "keelson/common/atomic_file.hpp"
#include "keelson/common/error.hpp"
#include "keelson/common/file_identity.hpp"
#include "keelson/common/output_folder.hpp"
#include "keelson/common/path_name.hpp"

namespace fs = std::filesystem;
using keelson::InputError;

namespace {

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void put(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

// Every regular file under `dir` by relative path, and the symbolic links as "-> target".
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> out;
  if (!fs::exists(fs::symlink_status(dir))) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string rel = e.path().lexically_relative(dir).generic_string();
    if (e.is_symlink())
      out[rel] = "-> " + fs::read_symlink(e.path()).string();
    else if (e.is_regular_file())
      out[rel] = read(e.path());
  }
  return out;
}

// The file-size limit of a full disk while in scope.
class DiskFull {
 public:
  explicit DiskFull(rlim_t bytes) {
    ::getrlimit(RLIMIT_FSIZE, &saved_);
    old_handler_ = ::signal(SIGXFSZ, SIG_IGN);
    rlimit l = saved_;
    l.rlim_cur = bytes;
    ::setrlimit(RLIMIT_FSIZE, &l);
  }
  ~DiskFull() {
    ::setrlimit(RLIMIT_FSIZE, &saved_);
    ::signal(SIGXFSZ, old_handler_);
  }

 private:
  rlimit saved_{};
  sighandler_t old_handler_;
};

class OutputSafetyTest : public ::testing::Test {
 protected:
  // A memory file system where there is one: the properties below publish hundreds of times,
  // and each publish syncs every file (0.1 s on a busy disk; nothing on tmpfs).
  static fs::path scratch_root() {
    std::error_code ec;
    return fs::is_directory("/dev/shm", ec) && ::access("/dev/shm", W_OK) == 0
               ? fs::path("/dev/shm")
               : fs::temp_directory_path();
  }
  void SetUp() override {
    dir_ = scratch_root() / ("keelson_outsafe_" + std::to_string(::getpid()) + "_" +
                             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  // Entries of dir_ other than `keep` (temporaries and leftovers).
  std::vector<std::string> strays(const std::set<std::string>& keep) const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_))
      if (!keep.count(e.path().filename().string())) out.push_back(e.path().filename().string());
    return out;
  }
  fs::path dir_;
};

// --- names that become paths -------------------------------------------------------------------

TEST(PathName, RefusesEverythingThatIsNotOneSafeComponent) {
  for (const std::string& bad :
       {std::string(""), std::string("."), std::string(".."), std::string("../../../victim"),
        std::string("a/b"), std::string("a\\b"), std::string("a\0b", 3), std::string("-rf"),
        std::string(".hidden"), std::string(65, 'x'), std::string("con"), std::string("NUL.txt"),
        std::string("com1"), std::string("a b"), std::string("line\nbreak"),
        std::string("caf\xc3\xa9"), std::string("*"), std::string("a:b")}) {
    EXPECT_NE(keelson::path_component_problem(bad), "") << bad;
    EXPECT_THROW(keelson::check_path_component(bad, "loops[0].name"), InputError) << bad;
  }
  for (const std::string& good :
       std::vector<std::string>{"depth", "lqr-depth", "x1.2", "a+b", "heading_2", "console", "com0",
                                std::string(64, 'y')})
    EXPECT_EQ(keelson::path_component_problem(good), "") << good;
  // The message shows a NUL or newline escaped, so that it cannot cut or forge a line.
  const std::string m = keelson::path_component_problem(std::string("a\0b\n", 4));
  EXPECT_EQ(m.find('\n'), std::string::npos);
  EXPECT_NE(m.find("\\x00"), std::string::npos);
  EXPECT_EQ(keelson::relative_path_problem("runs/lqr-depth.csv"), "");
  EXPECT_NE(keelson::relative_path_problem("runs/../../x"), "");
  EXPECT_NE(keelson::relative_path_problem("/etc/passwd"), "");
  EXPECT_NE(keelson::relative_path_problem("runs//x"), "");
}

// --- atomic files ----------------------------------------------------------------------------

TEST_F(OutputSafetyTest, APlantedLinkAtTheOldTemporaryNameIsNeverFollowed) {
  const fs::path victim = dir_ / "victim", out = dir_ / "out.json";
  put(victim, "precious");
  // The temporary name of keelson 0.1.0 (<path>.tmp-<pid>), and the new pattern's prefix.
  fs::create_symlink(victim, out.string() + ".tmp-" + std::to_string(::getpid()));
  keelson::write_file_atomically(out, "{}\n");
  EXPECT_EQ(read(victim), "precious");
  EXPECT_EQ(read(out), "{}\n");
  EXPECT_TRUE(fs::is_symlink(out.string() + ".tmp-" + std::to_string(::getpid())));
}

TEST_F(OutputSafetyTest, ALinkToAFileUpdatesTheFileAndKeepsTheLink) {
  put(dir_ / "real.json", "old");
  fs::create_symlink("real.json", dir_ / "link.json");
  keelson::write_file_atomically(dir_ / "link.json", "new");
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir_ / "link.json")));
  EXPECT_EQ(read(dir_ / "real.json"), "new");
  EXPECT_EQ(strays({"real.json", "link.json"}), std::vector<std::string>{});
}

TEST_F(OutputSafetyTest, ALinkToNothingIsRefusedAndCreatesNothing) {
  fs::create_symlink(dir_ / "nowhere" / "x", dir_ / "dangling");
  EXPECT_THROW(keelson::write_file_atomically(dir_ / "dangling", "x"), InputError);
  EXPECT_FALSE(fs::exists(dir_ / "nowhere"));
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir_ / "dangling")));
}

TEST_F(OutputSafetyTest, AFifoIsWrittenThroughNeverRenamedOver) {
  const fs::path fifo = dir_ / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string received;
  std::thread reader([&] { received = read(fifo); });
  keelson::write_file_atomically(fifo, "through the pipe\n");
  reader.join();
  EXPECT_EQ(received, "through the pipe\n");
  EXPECT_TRUE(fs::is_fifo(fs::symlink_status(fifo)));
  EXPECT_EQ(strays({"pipe"}), std::vector<std::string>{});
}

// Copies of /dev/null and /dev/full made in the scratch folder (root only), so that a regression
// could only ever replace these.
TEST_F(OutputSafetyTest, ACharacterDeviceIsWrittenThroughAndItsFailureReported) {
  const fs::path null_dev = dir_ / "null", full_dev = dir_ / "full";
  if (::mknod(null_dev.c_str(), S_IFCHR | 0666, ::makedev(1, 3)) != 0 ||
      ::mknod(full_dev.c_str(), S_IFCHR | 0666, ::makedev(1, 7)) != 0)
    GTEST_SKIP() << "cannot create device nodes here (not root, or a nodev file system)";
  keelson::write_file_atomically(null_dev, "discarded");
  EXPECT_TRUE(fs::is_character_file(fs::symlink_status(null_dev)));
  try {
    keelson::write_file_atomically(full_dev, "no space");
    ADD_FAILURE() << "a write to a full device succeeded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("No space"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::is_character_file(fs::symlink_status(full_dev)));
  EXPECT_EQ(strays({"null", "full"}), std::vector<std::string>{});
}

TEST_F(OutputSafetyTest, AFolderIsRefused) {
  fs::create_directories(dir_ / "d");
  EXPECT_THROW(keelson::write_file_atomically(dir_ / "d", "x"), InputError);
  EXPECT_TRUE(fs::is_directory(dir_ / "d"));
}

TEST_F(OutputSafetyTest, AFullDiskLeavesTheOldFileAndNoTemporary) {
  put(dir_ / "out.csv", "old");
  {
    const DiskFull full(4096);
    EXPECT_THROW(keelson::write_file_atomically(dir_ / "out.csv", std::string(100000, 'x')),
                 InputError);
  }
  EXPECT_EQ(read(dir_ / "out.csv"), "old");
  EXPECT_EQ(strays({"out.csv"}), std::vector<std::string>{});
}

TEST_F(OutputSafetyTest, ANewFileGetsTheUmaskPermissionsNotMkstemps) {
  keelson::write_file_atomically(dir_ / "new.json", "{}");
  const mode_t mask = ::umask(022);
  ::umask(mask);
  EXPECT_EQ(fs::status(dir_ / "new.json").permissions(), static_cast<fs::perms>(0666 & ~mask));
}

TEST_F(OutputSafetyTest, AnInputOfThisProcessIsNeverOverwritten) {
  put(dir_ / "data.csv", "t,x\n0,1\n");
  fs::create_symlink("data.csv", dir_ / "alias.csv");
  keelson::note_input_file((dir_ / "." / "data.csv").string());
  EXPECT_THROW(keelson::write_file_atomically(dir_ / "data.csv", "fit"), InputError);
  EXPECT_THROW(keelson::write_file_atomically(dir_ / "alias.csv", "fit"), InputError);
  EXPECT_EQ(read(dir_ / "data.csv"), "t,x\n0,1\n");
  EXPECT_TRUE(keelson::same_file(dir_ / "alias.csv", dir_ / "data.csv"));
}

TEST_F(OutputSafetyTest, SeveralFilesAreWrittenAllOrNone) {
  const fs::path out = dir_ / "code";
  {
    const DiskFull full(4096);
    EXPECT_THROW(
        keelson::write_files_atomically(
            {{out / "k.hpp", "small header"}, {out / "k_selftest.cpp", std::string(1 << 16, 'x')}}),
        InputError);
  }
  EXPECT_FALSE(fs::exists(out));  // neither file, nor the folder made for them
  keelson::write_files_atomically({{out / "k.hpp", "h"}, {out / "k_selftest.cpp", "t"}});
  EXPECT_EQ(snapshot(out),
            (std::map<std::string, std::string>{{"k.hpp", "h"}, {"k_selftest.cpp", "t"}}));
}

// --- output folders --------------------------------------------------------------------------

const std::map<std::string, std::string> kRunA = {{"summary.json", "{\"a\": 1}\n"},
                                                  {"linear/depth.json", "A"},
                                                  {"runs/lqr-descent.csv", "t\n0\n"}};
const std::map<std::string, std::string> kRunB = {{"summary.json", "{\"b\": 2}\n"},
                                                  {"code/lqr-depth/k.hpp", "B"}};

std::map<std::string, std::string> without_marker(std::map<std::string, std::string> s) {
  s.erase(keelson::kOutputMarker);
  return s;
}

TEST_F(OutputSafetyTest, AFolderWithASummaryJsonButNoMarkerIsNeverReplaced) {
  const fs::path out = dir_ / "out";
  fs::create_directories(out);
  put(out / "summary.json", "{}");
  put(out / "thesis.tex", "years of work");
  EXPECT_THROW(keelson::check_output_folder(out), InputError);
  EXPECT_THROW(keelson::publish_output_folder(out, kRunA), InputError);
  EXPECT_EQ(read(out / "thesis.tex"), "years of work");
  EXPECT_EQ(strays({"out"}), std::vector<std::string>{});
}

TEST_F(OutputSafetyTest, AReplaceLeavesExactlyTheNewFilesAndNoLeftovers) {
  const fs::path out = dir_ / "out";
  EXPECT_EQ(keelson::publish_output_folder(out, kRunA), std::vector<std::string>{});
  EXPECT_EQ(without_marker(snapshot(out)), kRunA);
  EXPECT_EQ(keelson::publish_output_folder(out, kRunB), std::vector<std::string>{});
  EXPECT_EQ(without_marker(snapshot(out)), kRunB);
  EXPECT_FALSE(fs::exists(out / "linear"));  // the old run's folders went with it
  EXPECT_EQ(strays({"out"}), std::vector<std::string>{});
  const auto marker = nlohmann::json::parse(read(out / keelson::kOutputMarker));
  EXPECT_EQ(marker["written_by"], "keelson");
  EXPECT_EQ(marker["files"].size(), kRunB.size());
  EXPECT_FALSE(marker["keelson_version"].get<std::string>().empty());
}

TEST_F(OutputSafetyTest, AUserFileOrAnEditedOutputInTheFolderIsRefusedAndKept) {
  const fs::path out = dir_ / "out";
  keelson::publish_output_folder(out, kRunA);
  put(out / "linear" / "notes.txt", "mine");
  EXPECT_THROW(keelson::publish_output_folder(out, kRunB), InputError);
  EXPECT_EQ(read(out / "linear" / "notes.txt"), "mine");
  fs::remove(out / "linear" / "notes.txt");
  put(out / "summary.json", "{\"edited\": true}\n");
  try {
    keelson::publish_output_folder(out, kRunB);
    ADD_FAILURE() << "an edited output was replaced";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("summary.json"), std::string::npos) << e.what();
  }
  EXPECT_EQ(read(out / "summary.json"), "{\"edited\": true}\n");
  fs::create_symlink("/etc/passwd", out / "runs" / "lqr-descent2.csv");
  EXPECT_THROW(keelson::check_output_folder(out), InputError);
  EXPECT_EQ(strays({"out"}), std::vector<std::string>{});
}

TEST_F(OutputSafetyTest, AForgedOrBrokenMarkerIsRefused) {
  const fs::path out = dir_ / "out";
  const auto forge = [&](const std::string& marker) {
    fs::remove_all(out);
    fs::create_directories(out);
    put(out / "thesis.tex", "years of work");
    put(out / keelson::kOutputMarker, marker);
    EXPECT_THROW(keelson::publish_output_folder(out, kRunA), InputError) << marker;
    EXPECT_EQ(read(out / "thesis.tex"), "years of work") << marker;
  };
  forge("{not json");
  forge("[]");
  forge(R"({"written_by": "someone", "format": 1, "keelson_version": "0.1.0", "pid": 1,
            "files": [{"path": "thesis.tex", "bytes": 13, "fnv1a64": "0"}], "folders": []})");
  // Listed, but not with the size and hash keelson would have recorded.
  forge(R"({"written_by": "keelson", "format": 1, "keelson_version": "0.1.0", "pid": 1,
            "files": [{"path": "thesis.tex", "bytes": 13, "fnv1a64": "0000000000000000"}],
            "folders": []})");
  forge(R"({"written_by": "keelson", "format": 1, "keelson_version": "0.1.0", "pid": 1,
            "files": [{"path": "../thesis.tex", "bytes": 13, "fnv1a64": "0"}], "folders": []})");
  // The marker as a link to a real marker elsewhere.
  keelson::publish_output_folder(dir_ / "real", kRunA);
  fs::remove_all(out);
  fs::create_directories(out);
  put(out / "thesis.tex", "years of work");
  fs::create_symlink(dir_ / "real" / keelson::kOutputMarker, out / keelson::kOutputMarker);
  EXPECT_THROW(keelson::publish_output_folder(out, kRunA), InputError);
  EXPECT_EQ(read(out / "thesis.tex"), "years of work");
}

TEST_F(OutputSafetyTest, NotAFolderALinkOrDotIsRefused) {
  put(dir_ / "file", "x");
  EXPECT_THROW(keelson::publish_output_folder(dir_ / "file", kRunA), InputError);
  EXPECT_EQ(read(dir_ / "file"), "x");
  fs::create_directories(dir_ / "target");
  fs::create_symlink("target", dir_ / "link");
  EXPECT_THROW(keelson::publish_output_folder(dir_ / "link", kRunA), InputError);
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir_ / "link")));
  EXPECT_THROW(keelson::publish_output_folder(dir_ / ".", kRunA), InputError);
  EXPECT_THROW(keelson::publish_output_folder(dir_ / "x" / "..", kRunA), InputError);
  EXPECT_THROW(keelson::publish_output_folder(dir_ / "out", {{"../escape", "x"}}), InputError);
  EXPECT_FALSE(fs::exists(dir_ / "escape"));
}

TEST_F(OutputSafetyTest, AnEmptyFolderIsFilled) {
  fs::create_directories(dir_ / "out");
  keelson::publish_output_folder(dir_ / "out", kRunA);
  EXPECT_EQ(without_marker(snapshot(dir_ / "out")), kRunA);
  EXPECT_EQ(strays({"out"}), std::vector<std::string>{});
}

TEST_F(OutputSafetyTest, AKilledRunsLeftoversAreRecognisedRemovedOrRestored) {
  const fs::path out = dir_ / "out";
  // A staging folder of a killed run: keelson's marker lists everything in it.
  keelson::publish_output_folder(dir_ / "x", kRunA);
  fs::rename(dir_ / "x", dir_ / ".out.keelson-stage-AbC123");
  // One that holds a file keelson did not write: left, and reported.
  keelson::publish_output_folder(dir_ / "y", kRunA);
  put(dir_ / "y" / "mine.txt", "mine");
  fs::rename(dir_ / "y", dir_ / ".out.keelson-stage-XyZ789");
  const auto notes = keelson::publish_output_folder(out, kRunB);
  EXPECT_FALSE(fs::exists(dir_ / ".out.keelson-stage-AbC123"));
  EXPECT_EQ(read(dir_ / ".out.keelson-stage-XyZ789" / "mine.txt"), "mine");
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_EQ(without_marker(snapshot(out)), kRunB);
  // The old copy of a run killed between its two renames, with DIR missing: moved back.
  fs::rename(out, dir_ / ".out.keelson-old-Q1w2E3");
  keelson::check_output_folder(out);
  const auto restored = keelson::publish_output_folder(out, kRunA);
  EXPECT_NE(restored.at(0).find("restored"), std::string::npos);
  EXPECT_EQ(without_marker(snapshot(out)), kRunA);
  EXPECT_FALSE(fs::exists(dir_ / ".out.keelson-old-Q1w2E3"));
  // keelson 0.1.0's staging folder (DIR.tmp-<pid>) has no marker: reported, never removed.
  fs::create_directories(dir_ / "out.tmp-4242");
  put(dir_ / "out.tmp-4242" / "summary.json", "{}");
  const auto legacy = keelson::publish_output_folder(out, kRunB);
  ASSERT_EQ(legacy.size(), 2u);  // and the stage with a file of the user's, still there
  EXPECT_NE((legacy[0] + legacy[1]).find("out.tmp-4242': perhaps"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir_ / "out.tmp-4242" / "summary.json"));
}

// Property: whatever sequence of runs and full-disk failures, the folder is always exactly the
// last successful run's files, and nothing is left beside it.
TEST_F(OutputSafetyTest, RandomRunsAndFailuresLeaveTheFolderOldOrNewNeverMixed) {
  std::mt19937 rng(20);
  const fs::path out = dir_ / "out";
  std::map<std::string, std::string> expected;
  const std::vector<std::string> names = {"summary.json",         "trim.json",
                                          "linear/depth.json",    "runs/lqr-descent.csv",
                                          "code/lqr-depth/k.hpp", "code/lqr-depth/k_selftest.cpp"};
  for (int step = 0; step < 60; ++step) {
    std::map<std::string, std::string> files;
    for (const auto& n : names)
      if (rng() % 3 != 0)
        files[n] = std::to_string(step) + ":" +
                   std::string(rng() % 20000, 'a' + static_cast<char>(step % 26));
    const bool fail = rng() % 2 == 0;
    try {
      const DiskFull full(fail ? 2000 + rng() % 8000 : RLIM_INFINITY);
      keelson::publish_output_folder(out, files);
      expected = files;
    } catch (const InputError&) {
    }
    ASSERT_EQ(without_marker(snapshot(out)), expected) << "step " << step;
    ASSERT_EQ(strays({"out"}), std::vector<std::string>{}) << "step " << step;
  }
}

// Property: a run killed (SIGKILL) at any moment leaves the folder as one complete run, and the
// next run recognises what it left. Where the kill lands varies; the claim holds wherever it does.
TEST_F(OutputSafetyTest, ARunKilledAnywhereLeavesOneCompleteRun) {
  const fs::path out = dir_ / "out";
  std::mt19937 rng(7);
  for (int trial = 0; trial < 12; ++trial) {
    int ready[2];
    ASSERT_EQ(::pipe(ready), 0);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      ::close(ready[0]);
      for (int gen = 0;; ++gen) {
        std::map<std::string, std::string> files;
        for (int k = 0; k < 40; ++k)
          files["runs/r" + std::to_string(k) + ".csv"] =
              std::to_string(gen) + std::string(3000, 'g');
        try {
          keelson::publish_output_folder(out, files);
        } catch (...) {
          ::_exit(3);
        }
        if (::write(ready[1], "x", 1) != 1) ::_exit(4);
      }
    }
    ::close(ready[1]);
    char c;
    ASSERT_EQ(::read(ready[0], &c, 1), 1);  // one run complete
    std::this_thread::sleep_for(std::chrono::microseconds(rng() % 20000));
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    ::close(ready[0]);
    ASSERT_TRUE(WIFSIGNALED(status)) << "the writer failed: exit " << WEXITSTATUS(status);
    // Right after the kill: one whole run (renameat2 exchanges in one step), as keelson wrote it.
    EXPECT_NO_THROW(keelson::check_output_folder(out));
    const auto left = without_marker(snapshot(out));
    ASSERT_EQ(left.size(), 40u) << "trial " << trial;
    for (const auto& [rel, text] : left)
      EXPECT_EQ(text, left.begin()->second) << rel << " is from another run than the rest";
    // The next run restores or removes the leftovers, then the folder is one run, all of it.
    keelson::publish_output_folder(out, {{"summary.json", std::to_string(trial)}});
    EXPECT_EQ(without_marker(snapshot(out)),
              (std::map<std::string, std::string>{{"summary.json", std::to_string(trial)}}));
    ASSERT_EQ(strays({"out"}), std::vector<std::string>{}) << "trial " << trial;
  }
}

}  // namespace
