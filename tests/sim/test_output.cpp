// The fixed-buffer writer (shortest round-trip numbers, memory bounded), the atomic output file and its
// set (special files, aliasing, two-phase commit, clean-up on signals), escaping and the input limits.
#include <gtest/gtest.h>

#include <bioquad/sim/escape.hpp>
#include <bioquad/sim/input_limits.hpp>
#include <bioquad/sim/output.hpp>

#include <csignal>
#include <sys/stat.h>
#include <sys/wait.h>

#include <charconv>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>
#include <vector>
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

TEST_F(SimOutput, SpecialFilesAreWrittenToNotReplaced) {
  // GIVEN /dev/null (a character device) THEN it is opened directly: no temporary, still a device after commit.
  std::string error;
  auto file = OutputFile::create("/dev/null", error);
  ASSERT_TRUE(file) << error;
  EXPECT_EQ(file->kind(), OutputFile::Kind::special);
  EXPECT_TRUE(file->temp_path().empty());
  BufferedWriter out(file->fd());
  out.put("discarded\n");
  ASSERT_TRUE(out.flush());
  ASSERT_TRUE(file->commit(error)) << error;
  struct stat st {};
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  // AND /dev/full reports its write error
  auto full = OutputFile::create("/dev/full", error);
  ASSERT_TRUE(full) << error;
  BufferedWriter fw(full->fd());
  fw.put("x");
  EXPECT_FALSE(fw.flush());
  EXPECT_EQ(fw.error(), ENOSPC);
  // AND a FIFO without a reader is refused at once instead of blocking
  const fs::path fifo = dir / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_FALSE(OutputFile::create(fifo.string(), error));
  EXPECT_NE(error.find("no reader"), std::string::npos) << error;
  EXPECT_EQ(entries(), 1u);
}

TEST_F(SimOutput, ASymbolicLinkKeepsPointingAtTheNewFileAndModesAreKept) {
  const fs::path target = dir / "target.csv", link = dir / "link.csv";
  std::ofstream(target) << "old\n";
  ::chmod(target.c_str(), 0640);
  fs::create_symlink(target, link);
  std::string error;
  auto file = OutputFile::create(link.string(), error);
  ASSERT_TRUE(file) << error;
  BufferedWriter out(file->fd());
  out.put("new\n");
  ASSERT_TRUE(out.flush());
  ASSERT_TRUE(file->commit(error)) << error;
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(slurp(target), "new\n");
  struct stat st {};
  ASSERT_EQ(::stat(target.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0640u);
  EXPECT_EQ(entries(), 2u);
  // AND a link to nothing is refused (replacing it would turn the link into a file)
  fs::create_symlink(dir / "nothing", dir / "dangling.csv");
  EXPECT_FALSE(OutputFile::create((dir / "dangling.csv").string(), error));
  EXPECT_NE(error.find("symbolic link to nothing"), std::string::npos) << error;
}

TEST_F(SimOutput, TemporaryNamesNeverCollide) {
  // GIVEN the same path opened twice in one process, and a stale temporary of an earlier run with this pid
  const fs::path path = dir / "run.csv";
  std::ofstream(dir / (".run.csv." + std::to_string(::getpid()) + ".00000000.tmp")) << "stale\n";
  std::string error;
  auto a = OutputFile::create(path.string(), error);
  auto b = OutputFile::create(path.string(), error);
  ASSERT_TRUE(a && b) << error;
  EXPECT_NE(a->temp_path(), b->temp_path());
  EXPECT_EQ(entries(), 3u);
}

TEST_F(SimOutput, AnOutputSetRefusesAliasesByInodeAndByCanonicalPath) {
  const fs::path input = dir / "scenario.toml", hard = dir / "hard.csv";
  std::ofstream(input) << "schema_version = 1\n";
  fs::create_hard_link(input, hard);
  const std::string here = fs::current_path().string();
  fs::current_path(dir);
  std::string error;
  {
    OutputSet set;
    ASSERT_TRUE(set.add_input("the scenario file", "scenario.toml", error)) << error;
    EXPECT_FALSE(set.add_output("--out", "./scenario.toml", error));
    EXPECT_NE(error.find("names the scenario file"), std::string::npos) << error;
    EXPECT_FALSE(set.add_output("--out", "hard.csv", error));  // a hard link: same inode
    ASSERT_TRUE(set.add_output("--out", "run.csv", error)) << error;
    EXPECT_FALSE(set.add_output("--summary", "./run.csv", error));  // does not exist yet: canonical path
    EXPECT_EQ(error, "--out and --summary name the same file './run.csv'");
    EXPECT_FALSE(set.add_output("--summary", "../" + dir.filename().string() + "/run.csv", error));
    ASSERT_TRUE(set.add_output("--summary", "/dev/null", error)) << error;
    ASSERT_TRUE(set.add_output("--other", "/dev/null", error)) << error;  // a character device twice is fine
  }
  fs::current_path(here);
  EXPECT_EQ(entries(), 2u);  // abandoned: no temporary left
}

TEST_F(SimOutput, CommitAllRenamesEveryOutputOrNone) {
  const fs::path a = dir / "a.csv", b = dir / "b.json";
  std::ofstream(a) << "old a\n";
  std::ofstream(b) << "old b\n";
  std::string error;
  {
    OutputSet set;
    OutputFile* fa = set.add_output("--out", a.string(), error);
    OutputFile* fb = set.add_output("--summary", b.string(), error);
    ASSERT_TRUE(fa && fb) << error;
    ASSERT_TRUE(write_all(fa->fd(), "new a\n", errno));
    set.abandon();  // e.g. the summary could not be written: the CSV is not committed either
  }
  EXPECT_EQ(slurp(a), "old a\n");
  EXPECT_EQ(slurp(b), "old b\n");
  EXPECT_EQ(entries(), 2u);
  OutputSet set;
  OutputFile* fa = set.add_output("--out", a.string(), error);
  OutputFile* fb = set.add_output("--summary", b.string(), error);
  ASSERT_TRUE(fa && fb) << error;
  int err = 0;
  ASSERT_TRUE(write_all(fa->fd(), "new a\n", err) && write_all(fb->fd(), "new b\n", err));
  ASSERT_TRUE(set.commit_all(error)) << error;
  EXPECT_EQ(slurp(a), "new a\n");
  EXPECT_EQ(slurp(b), "new b\n");
  EXPECT_EQ(entries(), 2u);
}

TEST_F(SimOutput, ARenameThatFailsAfterTheChecksPutsBackWhatTheEarlierOnesReplaced) {
  // GIVEN three outputs, the first two existing, WHEN the third's rename fails after every check passed
  // (its path became a non-empty directory) THEN the first two are as they were, the new file that had
  // no predecessor is gone, and no temporary or kept copy is left.
  for (const bool first_existed : {true, false}) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    const fs::path a = dir / "a.csv", b = dir / "b.json", c = dir / "c.txt";
    if (first_existed) std::ofstream(a) << "old a\n";
    std::ofstream(b) << "old b\n";
    std::string error;
    OutputSet set;
    int err = 0;
    for (const fs::path& p : {a, b, c}) {
      OutputFile* f = set.add_output(p.filename().string(), p.string(), error);
      ASSERT_TRUE(f) << error;
      ASSERT_TRUE(write_all(f->fd(), "new\n", err));
    }
    std::vector<std::size_t> renamed;
    set.before_rename = [&](std::size_t i) {
      renamed.push_back(i);
      if (i == 2) {
        fs::create_directories(c / "x");  // what a rename cannot replace
      }
    };
    EXPECT_FALSE(set.commit_all(error));
    EXPECT_NE(error.find("c.txt"), std::string::npos) << error;
    EXPECT_EQ(renamed, (std::vector<std::size_t>{0, 1, 2}));
    if (first_existed) EXPECT_EQ(slurp(a), "old a\n");
    else EXPECT_FALSE(fs::exists(a));
    EXPECT_EQ(slurp(b), "old b\n");
    EXPECT_EQ(entries(), first_existed ? 3u : 2u) << "a temporary or a kept copy is left";
  }
}

TEST_F(SimOutput, AnOutputWhoseDirectoryWentAwayIsFoundBeforeAnyRename) {
  // GIVEN the second output's directory removed after it was created THEN nothing is renamed at all
  const fs::path a = dir / "a.csv", sub = dir / "sub";
  fs::create_directories(sub);
  std::ofstream(a) << "old a\n";
  std::string error;
  OutputSet set;
  ASSERT_TRUE(set.add_output("--out", a.string(), error)) << error;
  ASSERT_TRUE(set.add_output("--summary", (sub / "s.json").string(), error)) << error;
  fs::remove_all(sub);
  bool renamed = false;
  set.before_rename = [&](std::size_t) { renamed = true; };
  EXPECT_FALSE(set.commit_all(error));
  EXPECT_FALSE(renamed);
  EXPECT_NE(error.find("s.json"), std::string::npos) << error;
  EXPECT_EQ(slurp(a), "old a\n");
  EXPECT_EQ(entries(), 1u);
}

TEST_F(SimOutput, ReservedOutputsAreCheckedByIdentityLikeCreatedOnes) {
  // A campaign's rows file and trajectories: checked against the inputs and each other, nothing created.
  const fs::path in = dir / "in.toml", out = dir / "rows.csv";
  std::ofstream(in) << "x\n";
  fs::create_symlink(in, dir / "link.csv");
  std::string error;
  OutputSet set;
  ASSERT_TRUE(set.add_input("the campaign file", in.string(), error)) << error;
  ASSERT_TRUE(set.reserve_output("--out", out.string(), error)) << error;
  EXPECT_FALSE(set.reserve_output("trajectory", (dir / "." / "rows.csv").string(), error));
  EXPECT_NE(error.find("--out and trajectory name the same file"), std::string::npos) << error;
  EXPECT_FALSE(set.reserve_output("trajectory", (dir / "link.csv").string(), error));
  EXPECT_NE(error.find("names the campaign file"), std::string::npos) << error;
  EXPECT_TRUE(set.reserve_output("trajectory", (dir / "t.csv").string(), error)) << error;
  EXPECT_EQ(entries(), 2u);
}

/// In a child: create an output, then raise `sig`; returns the child's wait status.
int status_of_child_killed_by(int sig, const fs::path& path) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    install_temp_cleanup();
    std::string error;
    auto file = OutputFile::create(path.string(), error);
    if (!file) ::_exit(10);
    ::raise(sig);
    ::_exit(11);  // not reached: the signal's default action ends the process
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return status;
}

TEST_F(SimOutput, EveryTerminatingSignalRemovesTheTemporaryAndKeepsItsStatus) {
  const fs::path path = dir / "run.csv";
  std::ofstream(path) << "old\n";
  for (const int sig : {SIGTERM, SIGHUP, SIGINT, SIGPIPE, SIGXFSZ, SIGQUIT, SIGALRM, SIGUSR1, SIGUSR2}) {
    const int status = status_of_child_killed_by(sig, path);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << "signal " << sig << " status " << status;
    EXPECT_EQ(entries(), 1u) << "signal " << sig;
    EXPECT_EQ(slurp(path), "old\n");
  }
}

/// In a child: `writers` threads create, write and commit (or discard) outputs in a loop until the child is
/// killed by `sig` after `delay_us`; returns the child's wait status.
int status_of_writing_child_killed_by(int sig, const fs::path& dir, int writers, int delay_us) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    install_temp_cleanup();
    std::vector<std::thread> threads;
    for (int w = 0; w < writers; ++w)
      threads.emplace_back([w, &dir] {
        for (long i = 0;; ++i) {
          std::string error;
          auto file =
              OutputFile::create((dir / ("out" + std::to_string(w) + "_" + std::to_string(i % 8))).string(), error);
          if (!file) ::_exit(10);
          int err = 0;
          if (!write_all(file->fd(), "row\n", err)) ::_exit(11);
          if (i % 2 == 0 && !file->commit(error)) ::_exit(12);  // odd ones are discarded by the destructor
        }
      });
    for (auto& t : threads) t.join();  // never: the writers loop until the signal ends the process
    ::_exit(13);
  }
  ::usleep(useconds_t(delay_us));
  ::kill(pid, sig);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return status;
}

TEST_F(SimOutput, ATerminatingSignalInAProgramWithThreadsLeavesNoTemporary) {
  // The signal is delivered to any thread that does not block it, possibly while another thread is between
  // creating its temporary and registering it, or creates one after the handler's clean-up. Each run kills
  // three writer threads at a different moment; no temporary may survive any of them.
  std::mt19937 random(20261215);
  for (int run = 0; run < 60; ++run) {
    const int sig = run % 3 == 0 ? SIGHUP : run % 3 == 1 ? SIGTERM : SIGPIPE;
    const int status = status_of_writing_child_killed_by(sig, dir, 3, 2000 + int(random() % 20000));
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << "run " << run << " status " << status;
    for (const auto& entry : fs::directory_iterator(dir)) {
      const std::string name = entry.path().filename().string();
      ASSERT_FALSE(name.size() > 4 && name.compare(name.size() - 4, 4, ".tmp") == 0)
          << "run " << run << " signal " << sig << " left " << name;
      ASSERT_EQ(slurp(entry.path()), "row\n") << name;  // every committed output is whole
    }
  }
}

TEST(SimEscape, OneLineAndMetadataValues) {
  EXPECT_EQ(one_line("plain text, 1.5 = x"), "plain text, 1.5 = x");
  EXPECT_EQ(one_line("a\nb\r\tc\x1b[31md\x7f\xc3\xa9"), "a\\nb\\r\\tc\\x1b[31md\\x7f\\xc3\\xa9");
  EXPECT_EQ(one_line("back\\slash"), "back\\slash");
  EXPECT_EQ(metadata_value("a\nx,y,z"), "a\\nx,y,z");
  EXPECT_EQ(metadata_value("back\\slash"), "back\\\\slash");
  for (const std::string& s : {one_line(std::string(1, '\0') + "\n\n"), metadata_value("\x1b\n\r")})
    for (const char c : s) EXPECT_TRUE(c >= 0x20 && c < 0x7f) << int(c);
}

TEST(SimInputLimits, DepthKeyPartsAndSizeAreBoundedOutsideStringsAndComments) {
  std::string deep_key = "[a";
  for (int i = 0; i < 40000; ++i) deep_key += ".a";
  deep_key += "]\n";
  auto e = check_input_limits("schema_version = 1\n" + deep_key);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->line, 2u);
  EXPECT_NE(e->message.find("dotted key of more than 32 parts"), std::string::npos) << e->message;
  EXPECT_TRUE(check_input_limits("a" + std::string(70, '.') + " = 1\n"));  // key/value, not a header
  EXPECT_TRUE(check_input_limits("x = " + std::string(33, '[')));
  EXPECT_TRUE(check_input_limits("x = {a = {b = " + std::string(31, '{')));
  EXPECT_TRUE(check_input_limits(std::string(input_limits.max_bytes + 1, '\n')));
  // THEN numbers, strings and comments full of dots and brackets are not counted
  std::string numbers = "p = [";
  for (int i = 0; i < 200; ++i) numbers += "1.5, ";
  numbers += "2.5]\n";
  EXPECT_FALSE(check_input_limits(numbers));
  EXPECT_FALSE(check_input_limits("name = \"" + std::string(100, '.') + std::string(100, '[') + "\"\n"));
  EXPECT_FALSE(check_input_limits("name =  + std::string(100, '{') + \n# " + std::string(100, '[') + "\n"));
  EXPECT_FALSE(check_input_limits("[controller.rate.sliding_filter]\nA = 1.0\n[[reference.waypoints]]\nt_s = 0.5\n"));
  EXPECT_FALSE(check_input_limits("w = [ { t_s = 1.5, p_W = [1.0, 2.0, 3.0] }, { t_s = 2.5 } ]\n"));
}

}  // namespace
