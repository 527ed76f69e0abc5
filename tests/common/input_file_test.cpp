// keelson/common/input_file.hpp: an input file is read whole up to a byte limit, whatever it is
// (a regular file, a device that never ends, a FIFO, a directory), and is noted as an input.
#include "keelson/common/input_file.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "keelson/common/error.hpp"
#include "keelson/common/file_identity.hpp"

namespace fs = std::filesystem;

namespace {

std::string error_of(const std::string& path, std::size_t max_bytes) {
  try {
    keelson::read_input_file(path, max_bytes);
  } catch (const keelson::InputError& e) {
    return e.what();
  }
  return "no error";
}

class InputFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("keelson_input_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// 200 kB (four chunks of 64 KiB and a partial one) come back byte for byte, and the file is noted.
TEST_F(InputFileTest, ReadsTheWholeFileAndNotesIt) {
  std::string text;
  for (int i = 0; i < 200000; ++i) text += static_cast<char>('a' + i % 26);
  const fs::path p = dir_ / "spec.yaml";
  std::ofstream(p, std::ios::binary) << text;
  EXPECT_EQ(keelson::read_input_file(p.string(), text.size()), text);
  EXPECT_TRUE(keelson::noted_input(p).has_value());
  EXPECT_EQ(error_of(p.string(), text.size() - 1),
            p.string() + ": more than the 199999 bytes keelson reads from one file");
}

// /dev/zero reports no size and never ends: the read stops at the limit.
TEST_F(InputFileTest, AnEndlessDeviceStopsAtTheLimit) {
  EXPECT_EQ(error_of("/dev/zero", 1 << 20),
            "/dev/zero: more than the 1048576 bytes keelson reads from one file");
}

// A FIFO has no size either; what its writer sends is read until it closes.
TEST_F(InputFileTest, AFifoIsReadUntilItsWriterCloses) {
  const fs::path p = dir_ / "pipe";
  ASSERT_EQ(::mkfifo(p.c_str(), 0600), 0);
  std::thread writer([&] { std::ofstream(p) << "a: 1\n"; });
  EXPECT_EQ(keelson::read_input_file(p.string()), "a: 1\n");
  writer.join();
}

TEST_F(InputFileTest, MissingFilesAndDirectoriesAreNamedWithTheReason) {
  const std::string missing = (dir_ / "missing.csv").string();
  EXPECT_EQ(error_of(missing, 100), "cannot read '" + missing + "': No such file or directory");
  EXPECT_EQ(error_of(dir_.string(), 100), "cannot read '" + dir_.string() + "': Is a directory");
}

}  // namespace
