#include <bioquad/sim/output.hpp>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <climits>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <iostream>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

namespace bioquad::sim {
namespace {

std::string describe_errno(const std::string& what, const std::string& path, int err) {
  return what + " '" + path + "': " + std::strerror(err);
}

// ---------------------------------------------------------------------------------------------------
// Standard descriptors
// ---------------------------------------------------------------------------------------------------
std::atomic<unsigned> closed_standard{0};  ///< bit n: descriptor n was closed at start

// ---------------------------------------------------------------------------------------------------
// The temporary files a terminating signal must remove. Fixed storage, no allocation: the handler reads
// it. A slot is free (0), being filled (1) or live (2); only live slots are unlinked.
// ---------------------------------------------------------------------------------------------------
constexpr int max_temp_files = 32;
char temp_names[max_temp_files][PATH_MAX];
std::atomic<int> temp_state[max_temp_files];
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler reads the registry");

constexpr int terminating_signals[] = {SIGHUP,  SIGINT,  SIGQUIT,   SIGTERM, SIGPIPE, SIGXFSZ,
                                       SIGXCPU, SIGALRM, SIGVTALRM, SIGPROF, SIGUSR1, SIGUSR2};

sigset_t terminating_set() noexcept {
  sigset_t set;
  sigemptyset(&set);
  for (const int s : terminating_signals) sigaddset(&set, s);
  return set;
}

/// Blocks the terminating signals for its lifetime (they are delivered when it ends).
class SignalsBlocked {
 public:
  SignalsBlocked() noexcept {
    const sigset_t set = terminating_set();
    pthread_sigmask(SIG_BLOCK, &set, &old_);  // this thread only: see FileStep for the others
  }
  ~SignalsBlocked() { pthread_sigmask(SIG_SETMASK, &old_, nullptr); }
  SignalsBlocked(const SignalsBlocked&) = delete;
  SignalsBlocked& operator=(const SignalsBlocked&) = delete;

 private:
  sigset_t old_;
};

// ---------------------------------------------------------------------------------------------------
// A step that creates or renames a temporary file is one step for the signal handler, in every thread.
// Blocking the signals (pthread_sigmask) only holds them off in the calling thread: in a program with several
// threads (bioquad_campaign's workers write trajectories) the handler can run in another thread while this
// one is between open() and mark_live(), or create a new temporary after the handler's unlink loop and
// before the process ends. So the handler first sets `terminating` and waits until no thread is inside a
// step, and a step that starts after it does nothing and waits for the end (Dekker's handshake on two
// sequentially consistent atomics: either the step sees `terminating`, or the handler sees the step).
// ---------------------------------------------------------------------------------------------------
std::atomic<int> file_steps_running{0};
std::atomic<bool> terminating{false};
thread_local int depth = 0;  ///< FileSteps this thread is inside (never read by the handler)
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler writes it");

class FileStep {
 public:
  FileStep() noexcept {
    if (depth++ > 0) return;  // a step inside a step (commit_all's renames): the outer one counts
    file_steps_running.fetch_add(1);
    if (terminating.load()) {
      file_steps_running.fetch_sub(1);
      for (;;) ::pause();  // a handler in another thread is ending the process; this thread's signals are blocked
    }
  }
  ~FileStep() {
    if (--depth == 0) file_steps_running.fetch_sub(1);
  }
  FileStep(const FileStep&) = delete;
  FileStep& operator=(const FileStep&) = delete;

 private:
  SignalsBlocked blocked_;  // first: no handler runs in this thread while the step is counted
};

/// Claims a slot and stores the name; the slot goes live only with mark_live (after the file exists).
int claim_slot(const std::string& name) noexcept {
  if (name.size() >= PATH_MAX) return -1;
  for (int i = 0; i < max_temp_files; ++i) {
    int expected = 0;
    if (temp_state[i].compare_exchange_strong(expected, 1)) {
      std::memcpy(temp_names[i], name.c_str(), name.size() + 1);
      return i;
    }
  }
  return -1;
}
void mark_live(int slot) noexcept { temp_state[slot].store(2); }
void release_slot(int slot) noexcept {
  if (slot >= 0) temp_state[slot].store(0);
}

extern "C" void remove_temps_and_reraise(int sig) {
  const int saved = errno;
  terminating.store(true);
  while (file_steps_running.load() != 0) {
    // another thread is inside a create or rename step (one system call): it ends, then none starts
  }
  remove_temp_files_now();
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  sigaction(sig, &dfl, nullptr);
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, sig);
  sigprocmask(SIG_UNBLOCK, &set, nullptr);
  raise(sig);  // the default action: the process ends with this signal's status
  errno = saved;
}

/// 64 random bits for temporary names (getrandom; a clock and a counter if it fails).
std::uint64_t random_bits() noexcept {
  std::uint64_t r = 0;
  if (getrandom(&r, sizeof r, GRND_NONBLOCK) == ssize_t(sizeof r)) return r;
  static std::atomic<std::uint64_t> counter{0};
  return std::uint64_t(std::chrono::steady_clock::now().time_since_epoch().count()) * 0x9E3779B97F4A7C15ull ^
         counter.fetch_add(1);
}

std::string directory_of(const std::string& path) {
  const std::size_t cut = path.find_last_of('/');
  if (cut == std::string::npos) return ".";
  return cut == 0 ? "/" : path.substr(0, cut);
}
std::string name_of(const std::string& path) {
  const std::size_t cut = path.find_last_of('/');
  return cut == std::string::npos ? path : path.substr(cut + 1);
}

/// Paths that stand for an already open descriptor: opened directly, never replaced.
bool is_descriptor_alias(const std::string& path) {
  return path.rfind("/dev/fd/", 0) == 0 || path.rfind("/dev/std", 0) == 0 || path.rfind("/proc/", 0) == 0;
}

/// The standard descriptor a name like /dev/stdout or /proc/self/fd/1 reopens, or -1.
int standard_descriptor_named(const std::string& path) {
  if (path == "/dev/stdin") return 0;
  if (path == "/dev/stdout") return 1;
  if (path == "/dev/stderr") return 2;
  for (const char* prefix : {"/dev/fd/", "/proc/self/fd/"}) {
    const std::string p(prefix);
    if (path.rfind(p, 0) == 0 && path.size() == p.size() + 1 && path.back() >= '0' && path.back() <= '2')
      return path.back() - '0';
  }
  return -1;
}

/// Opens a special file (or a descriptor alias) for writing without blocking on a FIFO with no reader.
int open_direct(const std::string& path, std::string& error) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) {
    error = errno == ENXIO ? "cannot write '" + path + "': a FIFO or socket with no reader"
                           : describe_errno("cannot write", path, errno);
    return -1;
  }
  const int flags = ::fcntl(fd, F_GETFL);
  struct stat st {};
  if (flags < 0 || ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK) != 0 || ::fstat(fd, &st) != 0 ||
      (S_ISREG(st.st_mode) && ::ftruncate(fd, 0) != 0)) {
    error = describe_errno("cannot write", path, errno);
    ::close(fd);
    return -1;
  }
  return fd;
}

void sync_directory(const std::string& dir) noexcept {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);  // best effort: the rename is already visible
  ::close(fd);
}

}  // namespace

int flush_standard_output() noexcept {
  errno = 0;
  std::cout.flush();
  if (std::fflush(stdout) == 0 && !std::ferror(stdout) && std::cout) return 0;
  int err = errno;
  if (err == 0 && ::write(STDOUT_FILENO, "", 0) < 0) err = errno;  // an earlier flush failed: ask again why
  return err != 0 ? err : EIO;
}

void guard_standard_descriptors() noexcept {
  for (int fd = 0; fd <= 2; ++fd) {
    if (::fcntl(fd, F_GETFD) != -1 || errno != EBADF) continue;
    closed_standard |= 1u << fd;
    // Read-only: a write to it fails with EBADF, as it did while it was closed.
    const int placeholder = ::open("/dev/null", O_RDONLY);
    if (placeholder >= 0 && placeholder != fd) {
      ::dup2(placeholder, fd);
      ::close(placeholder);
    }
  }
}

bool standard_output_was_closed() noexcept { return (closed_standard & (1u << STDOUT_FILENO)) != 0; }

void install_temp_cleanup(std::initializer_list<int> except) {
  for (const int sig : terminating_signals) {
    if (std::find(except.begin(), except.end(), sig) != except.end()) continue;
    struct sigaction current {};
    if (sigaction(sig, nullptr, &current) == 0 && current.sa_handler == SIG_IGN && sig != SIGPIPE && sig != SIGXFSZ)
      continue;  // ignored by whoever started us (nohup): stays ignored
    struct sigaction sa {};
    sa.sa_handler = remove_temps_and_reraise;
    sa.sa_mask = terminating_set();  // no second handler inside the first
    sa.sa_flags = 0;
    sigaction(sig, &sa, nullptr);
  }
}

void remove_temp_files_now() noexcept {
  for (int i = 0; i < max_temp_files; ++i)
    if (temp_state[i].load() == 2) ::unlink(temp_names[i]);
}

std::optional<FileIdentity> identify(const std::string& path, std::string& error) {
  FileIdentity id;
  struct stat st {};
  const int r = path == "-" ? ::fstat(STDOUT_FILENO, &st) : ::stat(path.c_str(), &st);
  if (r == 0) {
    id.exists = true;
    id.device = st.st_dev;
    id.inode = st.st_ino;
    id.character_device = S_ISCHR(st.st_mode);
    return id;
  }
  if (errno != ENOENT) {
    error = describe_errno("cannot create", path, errno);
    return std::nullopt;
  }
  char dir[PATH_MAX];
  if (::realpath(directory_of(path).c_str(), dir) == nullptr) {
    id.canonical = path;  // creating it will fail and say why
  } else {
    id.canonical = std::string(dir) + "/" + name_of(path);
  }
  return id;
}

bool same_file(const FileIdentity& a, const FileIdentity& b) noexcept {
  if (a.exists != b.exists) return false;
  if (!a.exists) return a.canonical == b.canonical;
  return a.device == b.device && a.inode == b.inode && !(a.character_device && b.character_device);
}

std::optional<OutputFile> OutputFile::create(const std::string& path, std::string& error) {
  if (path.empty()) {
    error = "cannot write '': an empty file name";
    return std::nullopt;
  }
  if (path == "-") {
    if (standard_output_was_closed()) {
      error = "cannot write '-': standard output is closed";
      return std::nullopt;
    }
    return OutputFile(Kind::standard_output, path, path, "", STDOUT_FILENO, -1);
  }
  if (is_descriptor_alias(path)) {
    const int standard = standard_descriptor_named(path);
    if (standard >= 0 && (closed_standard & (1u << standard)) != 0) {  // it would reopen the placeholder
      error = "cannot write '" + path + "': that descriptor is closed";
      return std::nullopt;
    }
    const int fd = open_direct(path, error);
    if (fd < 0) return std::nullopt;
    return OutputFile(Kind::special, path, path, "", fd, -1);
  }
  struct stat st {};
  std::string target = path;
  mode_t mode = 0666;
  bool keep_mode = false;
  if (::stat(path.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) {
      error = "cannot write '" + path + "': it is a directory";
      return std::nullopt;
    }
    if (!S_ISREG(st.st_mode)) {  // a device, FIFO or socket: written to, never replaced
      const int fd = open_direct(path, error);
      if (fd < 0) return std::nullopt;
      return OutputFile(Kind::special, path, path, "", fd, -1);
    }
    if (::access(path.c_str(), W_OK) != 0) {  // replacing a read-only file would bypass its permission
      error = describe_errno("cannot write", path, errno);
      return std::nullopt;
    }
    struct stat link {};
    if (::lstat(path.c_str(), &link) == 0 && S_ISLNK(link.st_mode)) {
      char resolved[PATH_MAX];
      if (::realpath(path.c_str(), resolved) == nullptr) {
        error = describe_errno("cannot write", path, errno);
        return std::nullopt;
      }
      target = resolved;  // replace the link's target, keep the link
    }
    mode = st.st_mode & 07777;
    keep_mode = true;
  } else if (errno == ENOENT) {
    struct stat link {};
    if (::lstat(path.c_str(), &link) == 0 && S_ISLNK(link.st_mode)) {
      error = "cannot write '" + path + "': a symbolic link to nothing";
      return std::nullopt;
    }
  } else {
    error = describe_errno("cannot create", path, errno);
    return std::nullopt;
  }
  const std::string name = name_of(target);
  if (name.empty() || name == "." || name == "..") {
    error = "cannot create '" + path + "': not a file name";
    return std::nullopt;
  }
  const std::string dir = directory_of(target);
  const std::string prefix =
      (dir == "/" ? "/" : dir + "/") + "." + name.substr(0, 200) + "." + std::to_string(::getpid()) + ".";
  for (int attempt = 0; attempt < 16; ++attempt) {
    char suffix[24];
    std::snprintf(suffix, sizeof suffix, "%08llx.tmp", (unsigned long long)(random_bits() & 0xffffffffull));
    const std::string temp = prefix + suffix;
    int fd = -1, err = 0, slot = -1;
    {
      const FileStep step;  // created and registered as one step, in every thread
      slot = claim_slot(temp);
      if (slot < 0) {
        error = "cannot create '" + path + "': too many open outputs or too long a path";
        return std::nullopt;
      }
      fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
      err = errno;
      if (fd >= 0) mark_live(slot);
      else release_slot(slot);
    }
    if (fd < 0) {
      if (err == EEXIST) continue;
      error = describe_errno("cannot create", path, err);
      return std::nullopt;
    }
    if (keep_mode) {
      if (::fchmod(fd, mode) != 0) { /* a file system without modes: keep the default */
      }
      if (::geteuid() == 0 && ::fchown(fd, st.st_uid, st.st_gid) != 0) { /* best effort */
      }
    }
    return OutputFile(Kind::replaced, path, target, temp, fd, slot);
  }
  error = "cannot create '" + path + "': no free temporary name";
  return std::nullopt;
}

OutputFile::OutputFile(Kind kind, std::string path, std::string target, std::string temp_path, int fd,
                       int slot) noexcept
    : kind_(kind),
      path_(std::move(path)),
      target_(std::move(target)),
      temp_path_(std::move(temp_path)),
      fd_(fd),
      slot_(slot) {}

OutputFile::OutputFile(OutputFile&& other) noexcept
    : kind_(other.kind_),
      path_(std::move(other.path_)),
      target_(std::move(other.target_)),
      temp_path_(std::move(other.temp_path_)),
      fd_(other.fd_),
      slot_(other.slot_),
      prepared_(other.prepared_) {
  other.kind_ = Kind::standard_output;
  other.temp_path_.clear();
  other.fd_ = -1;
  other.slot_ = -1;
}

OutputFile& OutputFile::operator=(OutputFile&& other) noexcept {
  std::swap(kind_, other.kind_);  // `other` now owns (and removes) what this held
  std::swap(path_, other.path_);
  std::swap(target_, other.target_);
  std::swap(temp_path_, other.temp_path_);
  std::swap(fd_, other.fd_);
  std::swap(slot_, other.slot_);
  std::swap(prepared_, other.prepared_);
  return *this;
}

OutputFile::~OutputFile() { discard(); }

void OutputFile::discard() noexcept {
  if (kind_ == Kind::special && fd_ >= 0) ::close(fd_);
  if (kind_ == Kind::replaced && !temp_path_.empty()) {
    if (fd_ >= 0) ::close(fd_);
    ::unlink(temp_path_.c_str());
    temp_path_.clear();
  }
  if (kind_ != Kind::standard_output) fd_ = -1;
  release_slot(slot_);
  slot_ = -1;
}

bool OutputFile::prepare(std::string& error) {
  if (prepared_ || kind_ != Kind::replaced || temp_path_.empty()) return true;
  // fsync: after a crash the renamed file is complete, not empty. EINVAL: a file system without it.
  const bool synced = ::fsync(fd_) == 0 || errno == EINVAL || errno == EROFS;
  const int err = errno;
  const int closed = ::close(fd_);
  fd_ = -1;
  if (!synced || closed != 0) {
    error = describe_errno("cannot write", path_, synced ? errno : err);
    return false;
  }
  prepared_ = true;
  return true;
}

bool OutputFile::commit(std::string& error) {
  if (kind_ != Kind::replaced || temp_path_.empty()) return true;
  if (!prepare(error)) {
    discard();
    return false;
  }
  {
    const FileStep step;  // renamed and unregistered as one step: the handler never unlinks it mid-rename
    if (::rename(temp_path_.c_str(), target_.c_str()) != 0) {
      error = describe_errno("cannot write", path_, errno);
      discard();
      return false;
    }
    temp_path_.clear();
    release_slot(slot_);
    slot_ = -1;
  }
  sync_directory(directory_of(target_));
  return true;
}

bool OutputFile::check_commit(std::string& error) const {
  if (kind_ != Kind::replaced || temp_path_.empty()) return true;
  struct stat st {};
  if (::lstat(temp_path_.c_str(), &st) != 0) {  // its directory was removed or renamed during the run
    error = describe_errno("cannot write", path_, errno);
    return false;
  }
  const std::string dir = directory_of(target_);
  struct stat d {};
  if (::stat(dir.c_str(), &d) != 0 || ::access(dir.c_str(), W_OK | X_OK) != 0) {
    error = describe_errno("cannot write", path_, errno);
    return false;
  }
  struct stat old {};
  const uid_t me = ::geteuid();
  // A sticky directory (/tmp) lets only the owner of a file, of the directory or root replace it.
  if ((d.st_mode & S_ISVTX) != 0 && ::lstat(target_.c_str(), &old) == 0 && me != 0 && old.st_uid != me &&
      d.st_uid != me) {
    error = describe_errno("cannot write", path_, EPERM) + " (another user's file in a sticky directory)";
    return false;
  }
  return true;
}

UniqueFd& UniqueFd::operator=(UniqueFd&& other) noexcept {
  if (this != &other) {
    close();
    fd_ = other.release();
  }
  return *this;
}

UniqueFd::~UniqueFd() { close(); }

int UniqueFd::release() noexcept {
  const int fd = fd_;
  fd_ = -1;
  return fd;
}

int UniqueFd::close() noexcept {
  if (fd_ < 0) return 0;
  const int r = ::close(fd_);
  fd_ = -1;
  return r == 0 ? 0 : errno;
}

std::string OutputSet::key_of(const FileIdentity& id) {
  if (!id.exists) return "p" + id.canonical;
  if (id.character_device) return "";  // /dev/null twice is harmless
  return "d" + std::to_string(id.device) + ":" + std::to_string(id.inode);
}

bool OutputSet::add_input(const std::string& label, const std::string& path, std::string& error) {
  std::optional<FileIdentity> id = identify(path, error);
  if (!id) return false;
  const std::string key = key_of(*id);
  if (!key.empty()) inputs_.emplace(key, Entry{label, path});
  return true;
}

bool OutputSet::check(const std::string& label, const std::string& path, std::string& key, std::string& error) const {
  std::optional<FileIdentity> id = identify(path, error);
  if (!id) return false;
  key = key_of(*id);
  if (path == "-" && standard_output_) {
    error = "two outputs name the same file '-'";
    return false;
  }
  if (key.empty()) return true;
  if (const auto in = inputs_.find(key); in != inputs_.end()) {
    error = label + " '" + path + "' names " + in->second.label + " '" + in->second.path + "', which is read";
    return false;
  }
  if (const auto out = outputs_.find(key); out != outputs_.end()) {
    error = out->second.label + " and " + label + " name the same file '" + path + "'";
    return false;
  }
  return true;
}

bool OutputSet::reserve_output(const std::string& label, const std::string& path, std::string& error) {
  std::string key;
  if (!check(label, path, key, error)) return false;
  if (!key.empty()) outputs_.emplace(key, Entry{label, path});
  standard_output_ = standard_output_ || path == "-";
  return true;
}

OutputFile* OutputSet::add_output(const std::string& label, const std::string& path, std::string& error) {
  std::string key;
  if (!check(label, path, key, error)) return nullptr;
  std::optional<OutputFile> file = OutputFile::create(path, error);
  if (!file) return nullptr;
  if (!key.empty()) outputs_.emplace(key, Entry{label, path});
  standard_output_ = standard_output_ || path == "-";
  files_.push_back(std::move(*file));
  return &files_.back();
}

namespace {

/// A hard link to the file a rename is about to replace, beside it, so the rename can be undone.
struct Backup {
  std::string target, link;  ///< link empty: there was no file at target
};

}  // namespace

bool OutputSet::commit_all(std::string& error) {
  for (OutputFile& f : files_)
    if (!f.prepare(error) || !f.check_commit(error)) {
      abandon();
      return false;
    }
  const FileStep step;  // all renamed, or all put back, in every thread
  std::vector<Backup> backups;
  const auto undo = [&backups]() noexcept {
    for (auto b = backups.rbegin(); b != backups.rend(); ++b)
      if (b->link.empty()) ::unlink(b->target.c_str());
      else ::rename(b->link.c_str(), b->target.c_str());
  };
  std::size_t renamed = 0;
  const std::size_t to_rename = std::size_t(std::count_if(files_.begin(), files_.end(), [](const OutputFile& f) {
    return f.kind() == OutputFile::Kind::replaced && !f.temp_path().empty();
  }));
  for (std::size_t i = 0; i < files_.size(); ++i) {
    OutputFile& f = files_[i];
    if (f.kind() != OutputFile::Kind::replaced || f.temp_path().empty()) continue;
    if (++renamed < to_rename) {  // not the last rename: keep what it replaces until all succeeded
      Backup b{f.target(), ""};
      struct stat st {};
      if (::lstat(f.target().c_str(), &st) == 0) {
        b.link = f.temp_path() + ".old";
        if (::link(f.target().c_str(), b.link.c_str()) != 0) {
          error = describe_errno("cannot write", f.path(), errno) + " (no hard link to keep the old file by)";
          undo();
          abandon();
          return false;
        }
      }
      backups.push_back(std::move(b));
    }
    if (before_rename) before_rename(i);
    if (!f.commit(error)) {
      if (!backups.empty() && renamed < to_rename) {  // this one's own backup: nothing was replaced
        if (!backups.back().link.empty()) ::unlink(backups.back().link.c_str());
        backups.pop_back();
      }
      undo();
      abandon();
      return false;
    }
  }
  for (const Backup& b : backups)
    if (!b.link.empty()) ::unlink(b.link.c_str());
  return true;
}

void OutputSet::abandon() noexcept { files_.clear(); }

bool write_all(int fd, std::string_view text, int& error) noexcept {
  while (!text.empty()) {
    const ssize_t n = ::write(fd, text.data(), text.size());
    if (n > 0) {
      text.remove_prefix(std::size_t(n));
    } else if (n == 0) {
      error = EIO;
      return false;
    } else if (errno != EINTR) {
      error = errno;
      return false;
    }
  }
  return true;
}

BufferedWriter::BufferedWriter(int fd, std::size_t capacity) : fd_(fd), buffer_(capacity) {}

char* BufferedWriter::reserve(std::size_t n) {
  if (used_ + n > buffer_.size()) flush();
  return buffer_.data() + used_;
}

BufferedWriter& BufferedWriter::put(std::string_view text) {
  while (!text.empty()) {
    const std::size_t n = std::min(text.size(), buffer_.size());
    std::memcpy(reserve(n), text.data(), n);
    used_ += n;
    text.remove_prefix(n);
  }
  return *this;
}

BufferedWriter& BufferedWriter::put(char c) {
  *reserve(1) = c;
  ++used_;
  return *this;
}

BufferedWriter& BufferedWriter::put(double x) {
  constexpr std::size_t max_chars = 32;  // "-1.7976931348623157e+308" is 24
  char* p = reserve(max_chars);
  used_ = std::size_t(std::to_chars(p, p + max_chars, x).ptr - buffer_.data());
  return *this;
}

BufferedWriter& BufferedWriter::put(long long n) {
  constexpr std::size_t max_chars = 24;
  char* p = reserve(max_chars);
  used_ = std::size_t(std::to_chars(p, p + max_chars, n).ptr - buffer_.data());
  return *this;
}

bool BufferedWriter::flush() {
  if (error_ == 0 && used_ > 0) write_all(fd_, std::string_view(buffer_.data(), used_), error_);
  used_ = 0;
  return ok();
}

}  // namespace bioquad::sim
