// keelson/common/atomic_file.hpp: a file is written whole or not at all, and an output that is
// abandoned leaves neither its temporary nor the folders created for it (issue #11, "no error
// leaves a partial output behind").
#include "keelson/common/atomic_file.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace fs = std::filesystem;

namespace {

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("keelson_atomic_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  static std::string read(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

  fs::path dir_;
};

TEST_F(AtomicFileTest, CommitCreatesFoldersAndReplacesTheFile) {
  const fs::path path = dir_ / "a" / "b" / "out.csv";
  keelson::write_file_atomically(path, "first\n");
  keelson::write_file_atomically(path, "second\n");
  EXPECT_EQ(read(path), "second\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(path.parent_path()), fs::directory_iterator()),
            1);  // no temporary left beside it
}

TEST_F(AtomicFileTest, AbandonedFileLeavesNoTemporaryAndNoNewFolder) {
  const fs::path path = dir_ / "a" / "b" / "out.csv";
  {
    keelson::AtomicFile file(path);
    file.stream() << "partial";
    EXPECT_TRUE(fs::exists(path.parent_path()));
  }  // destroyed without commit(), as when a streamed simulation throws
  EXPECT_FALSE(fs::exists(dir_ / "a"));
  EXPECT_TRUE(fs::exists(dir_));  // existed before: kept
}

TEST_F(AtomicFileTest, AbandonedFileKeepsAFolderThatHoldsAnotherOutput) {
  const fs::path kept = dir_ / "out" / "summary.json";
  keelson::write_file_atomically(kept, "{}");
  { keelson::AtomicFile file(dir_ / "out" / "runs" / "run.csv"); }
  EXPECT_FALSE(fs::exists(dir_ / "out" / "runs"));
  EXPECT_EQ(read(kept), "{}");
  // The old file stays as it was when its replacement is abandoned.
  {
    keelson::AtomicFile file(kept);
    file.stream() << "[1, 2";
  }
  EXPECT_EQ(read(kept), "{}");
}

// A write killed after mkstemp leaves ".NAME.keelson-tmp-XXXXXX" beside NAME. The next write of
// NAME names it in a note and leaves it (nothing proves keelson wrote it); a file that only looks
// alike (another length, another target's prefix, a folder) is no temporary of NAME.
TEST_F(AtomicFileTest, ATemporaryLeftByAKilledWriteIsNamedNotRemoved) {
  const fs::path path = dir_ / "out.csv";
  keelson::write_file_atomically(path, "first\n");
  EXPECT_TRUE(keelson::take_write_notes().empty());
  std::ofstream(dir_ / ".out.csv.keelson-tmp-a1B2c3") << "half";
  std::ofstream(dir_ / ".out.csv.keelson-tmp-a1B2c") << "not one";
  std::ofstream(dir_ / ".other.csv.keelson-tmp-a1B2c3") << "not one";
  fs::create_directory(dir_ / ".out.csv.keelson-tmp-folder");
  keelson::write_file_atomically(path, "second\n");
  EXPECT_EQ(read(path), "second\n");
  const std::vector<std::string> notes = keelson::take_write_notes();
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_EQ(
      notes[0].rfind("found '" + (dir_ / ".out.csv.keelson-tmp-a1B2c3").string() +
                         "', probably the temporary of a keelson write of '" + path.string() + "'",
                     0),
      0u)
      << notes[0];
  EXPECT_EQ(read(dir_ / ".out.csv.keelson-tmp-a1B2c3"), "half");
  EXPECT_TRUE(keelson::take_write_notes().empty());  // taken once
}

}  // namespace
