// The fixed-buffer writer (shortest round-trip numbers, memory bounded) and the atomic output file.
#include <gtest/gtest.h>

#include <bioquad/sim/output.hpp>

#include <charconv>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;
using namespace bioquad::sim;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class SimOutput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("bioquad_output_test_" + std::to_string(::getpid()));
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  std::size_t entries() const {
    return std::size_t(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
  }
  fs::path dir;
};

TEST_F(SimOutput, NumbersRoundTripThroughASmallBuffer) {
  // GIVEN random doubles of every magnitude written through a 64-byte buffer (many flushes)
  // THEN each reads back bit-identical, in the shortest form (e.g. 0.1 is "0.1").
  std::mt19937_64 rng(7);
  std::vector<double> values = {0.1, -0.0, 1e-300, 5e-324, 1.7976931348623157e308, 8, -8, 1.0 / 3};
  for (int i = 0; i < 2000; ++i) {
    double x = 0;
    const std::uint64_t bits = rng();
    std::memcpy(&x, &bits, sizeof x);
    if (std::isfinite(x)) values.push_back(x);
  }
  const fs::path path = dir / "numbers.txt";
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  ASSERT_GE(fd, 0);
  BufferedWriter out(fd, 64);
  for (double x : values) out.put(x).put('\n');
  ASSERT_TRUE(out.flush());
  ::close(fd);

  std::istringstream in(slurp(path));
  std::string line;
  for (double expected : values) {
    ASSERT_TRUE(std::getline(in, line));
    double got = 0;
    std::from_chars(line.data(), line.data() + line.size(), got);
    EXPECT_EQ(std::memcmp(&got, &expected, sizeof got), 0) << line;
  }
  EXPECT_EQ(slurp(path).substr(0, 4), "0.1\n");
}

TEST_F(SimOutput, ExistingFileUntouchedUntilCommit) {
  // GIVEN an existing file WHEN a new one is written but not committed THEN the old content stays and
  // the temporary file is removed.
  const fs::path path = dir / "run.csv";
  std::ofstream(path) << "precious\n";
  {
    std::string error;
    auto file = OutputFile::create(path.string(), error);
    ASSERT_TRUE(file) << error;
    BufferedWriter out(file->fd());
    out.put("new\n");
    ASSERT_TRUE(out.flush());
    EXPECT_EQ(slurp(path), "precious\n");
    EXPECT_EQ(entries(), 2u);  // run.csv and its temporary
  }
  EXPECT_EQ(slurp(path), "precious\n");
  EXPECT_EQ(entries(), 1u);
}

TEST_F(SimOutput, CommitRenamesIntoPlace) {
  const fs::path path = dir / "run.csv";
  std::ofstream(path) << "old\n";
  std::string error;
  auto file = OutputFile::create(path.string(), error);
  ASSERT_TRUE(file) << error;
  BufferedWriter out(file->fd());
  out.put("new ").put(42LL).put('\n');
  ASSERT_TRUE(out.flush());
  ASSERT_TRUE(file->commit(error)) << error;
  EXPECT_EQ(slurp(path), "new 42\n");
  EXPECT_EQ(entries(), 1u);
}

TEST_F(SimOutput, BadPathsAreRefusedWithoutCreatingAnything) {
  std::string error;
  EXPECT_FALSE(OutputFile::create((dir / "missing" / "run.csv").string(), error));
  EXPECT_NE(error.find("No such file or directory"), std::string::npos) << error;
  EXPECT_FALSE(OutputFile::create(dir.string(), error));
  EXPECT_NE(error.find("is a directory"), std::string::npos) << error;
  EXPECT_EQ(entries(), 0u);
}

}  // namespace
