// Messages, standard output and signals of the command-line programs. front_end.hpp.
#include <bioquad/sim/front_end.hpp>

#include <bioquad/sim/escape.hpp>
#include <bioquad/sim/output.hpp>
#include <bioquad/sim/text.hpp>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <pthread.h>
#include <sys/resource.h>
#include <unistd.h>

namespace bioquad::sim {

void write_stderr(std::string_view text) noexcept {
  sigset_t pipe, old, pending;
  sigemptyset(&pipe);
  sigaddset(&pipe, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe, &old);
  sigpending(&pending);
  const bool was_pending = sigismember(&pending, SIGPIPE) == 1;
  std::fwrite(text.data(), 1, text.size(), stderr);
  std::fflush(stderr);
  std::clearerr(stderr);
  sigpending(&pending);
  if (!was_pending && sigismember(&pending, SIGPIPE) == 1) {
    const timespec now{0, 0};
    while (sigtimedwait(&pipe, nullptr, &now) < 0 && errno == EINTR) {}
  }
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
}

void FrontEnd::report(const char* kind, const std::string& what) const noexcept {
  try {
    write_stderr(std::string(program_) + ": " + kind + one_line(what) + "\n");
  } catch (...) {  // no memory for the message: its kind alone
    write_stderr(program_);
    write_stderr(": ");
    write_stderr(kind);
    write_stderr("(the message needs memory there is not)\n");
  }
}

int FrontEnd::error(int status, const std::string& what) const noexcept {
  report("error: ", what);
  return status;
}

int FrontEnd::write_output(OutputSet& files, const std::string& label, const std::string& path, const std::string& text,
                           int usage_status, int io_status) const {
  std::string error;
  OutputFile* file = files.add_output(label, path, error);
  if (file == nullptr) return this->error(usage_status, error);
  BufferedWriter w(file->fd());
  w.put(text);
  if (!w.flush()) {
    files.abandon();
    return this->error(io_status, "cannot write '" + path + "': " + std::strerror(w.error()));
  }
  if (!files.commit_all(error)) return this->error(io_status, error);
  return 0;
}

int FrontEnd::finish_stdout(int status, int io_status, int usage_status) const noexcept {
  const int err = flush_standard_output();
  if (err == 0) return status;
  report("error: ", std::string("cannot write standard output: ") + std::strerror(err));
  return status == 0 || status == usage_status ? io_status : status;
}

bool catch_signal(int sig, void (*handler)(int)) noexcept {
  struct sigaction current {};
  if (sigaction(sig, nullptr, &current) == 0 && current.sa_handler == SIG_IGN) return false;
  struct sigaction action {};
  action.sa_handler = handler;
  action.sa_flags = SA_RESTART;  // as signal(3): a write to a slow reader goes on after the handler
  sigemptyset(&action.sa_mask);
  return sigaction(sig, &action, nullptr) == 0;
}

namespace {

struct Body {
  int (*body)(int, char**);
  int argc;
  char** argv;
  int status;
};

extern "C" void* run_body(void* p) {
  Body& b = *static_cast<Body*>(p);
  b.status = b.body(b.argc, b.argv);
  return nullptr;
}

}  // namespace

int run_with_stack(int (*body)(int, char**), int argc, char** argv) noexcept {
  constexpr rlim_t wanted = rlim_t(8) << 20;
  struct rlimit limit {};
  if (::getrlimit(RLIMIT_STACK, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY || limit.rlim_cur >= wanted)
    return body(argc, argv);
  pthread_attr_t attr;
  if (pthread_attr_init(&attr) != 0) return body(argc, argv);
  Body b{body, argc, argv, 0};
  pthread_t thread;
  const bool sized = pthread_attr_setstacksize(&attr, std::size_t(wanted)) == 0;
  if (sized) pthread_setattr_default_np(&attr);  // the workers a campaign starts later
  const bool started = sized && pthread_create(&thread, &attr, run_body, &b) == 0;
  pthread_attr_destroy(&attr);
  if (!started) return body(argc, argv);
  pthread_join(thread, nullptr);
  return b.status;
}

std::optional<std::string> FlightOutputs::open(const std::string& scenario_file, const std::string* csv,
                                               const std::string* summary) {
  std::string error;
  if (csv != nullptr && csv->empty()) return "--out: an empty file name";
  if (summary != nullptr && summary->empty()) return "--summary: an empty file name";
  if (!scenario_file.empty() && !set_.add_input("the scenario file", scenario_file, error)) return error;
  if (csv != nullptr && !(csv_ = set_.add_output("--out", *csv, error))) return error;
  if (summary != nullptr && !(summary_ = set_.add_output("--summary", *summary, error))) return error;
  return std::nullopt;
}

std::string FlightOutputs::save(CsvWriter* writer, const BufferedWriter* out, const RunSummary& summary) {
  const auto write_error = [](const OutputFile* f, int err) {
    return "cannot write '" + f->path() + "': " + std::strerror(err);
  };
  std::string error;
  if (writer != nullptr && !writer->finish(summary.result)) error = write_error(csv_, out->error());
  if (error.empty() && summary_ != nullptr) {
    BufferedWriter json(summary_->fd());
    write_summary_json(json, summary);
    if (!json.flush()) error = write_error(summary_, json.error());
  }
  if (error.empty() && set_.commit_all(error)) return "";
  set_.abandon();
  return error;
}

FlightProgress::~FlightProgress() {
  if (printed_) write_stderr("\r\033[K");
}

bool FlightProgress::on_sample(const Sample& s) {
  if (show_ && s.k % 1024 == 0) {
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ > std::chrono::milliseconds(200)) {
      write_stderr(text::format("\rbioquad_sim: t = %.2f / %g s", s.t_s, duration_s_));
      last_ = now;
      printed_ = true;
    }
  }
  return *stop_ == 0;
}

RowProgress::RowProgress(long long total, bool quiet) noexcept
    : total_(total), quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0) {}

void RowProgress::row(long long steps) noexcept {
  ++done_;
  steps_ += steps;
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_ < (tty_ ? std::chrono::milliseconds(200) : std::chrono::milliseconds(10000)) && done_ < total_)
    return;
  last_ = now;
  print(now, done_ == total_);
  printed_final_ = done_ == total_;
}

void RowProgress::finish() noexcept {
  if (!quiet_ && !printed_final_) print(std::chrono::steady_clock::now(), true);
}

void RowProgress::print(std::chrono::steady_clock::time_point now, bool final) noexcept {
  const double s = std::chrono::duration<double>(now - start_).count();
  const double rate = s > 0 ? double(done_) / s : 0;
  const double eta = rate > 0 ? double(total_ - done_) / rate : 0;
  const double pct = total_ > 0 ? 100.0 * double(done_) / double(total_) : 100;
  const double msteps = s > 0 ? double(steps_) / s * 1e-6 : 0.0;
  char line[256];
  if (tty_) {
    char bar[31];
    const int full = int(pct * 30 / 100);
    for (int i = 0; i < 30; ++i) bar[i] = i < full ? '#' : '.';
    bar[30] = 0;
    std::snprintf(line, sizeof line,
                  "\r[%s] %5.1f %% %lld/%lld rows, %.1f rows/s, %.2f M drone-steps/s, ETA %.0f s\033[K%s", bar, pct,
                  done_, total_, rate, msteps, eta, final ? "\n" : "");
  } else {
    std::snprintf(line, sizeof line,
                  "bioquad_campaign: %lld/%lld rows (%.1f %%), %.1f rows/s, %.2f M drone-steps/s, ETA %.0f s\n", done_,
                  total_, pct, rate, msteps, eta);
  }
  write_stderr(line);
}

void CampaignTally::row(const FlightRow& r) {
  if (!rows_.append(r.csv)) stop_.store(true);  // one write(2) per row: a kill loses only flights in flight
  faults_ += r.status == "fault";
  invalid_ += r.status == "invalid";
  failed_ += !r.pass;
  progress_.row(r.samples);
}

void CampaignTally::trajectory_error(const std::string& e) {
  const std::lock_guard<std::mutex> guard(trajectory_lock_);
  if (trajectory_errors_++ == 0) {
    first_trajectory_error_ = e;
    program_.report("warning: ", e + " (the flights go on; further trajectory errors are counted)");
  }
}

bool CampaignTally::finish(long long written, const std::string& path, std::string& error) {
  progress_.finish();
  if (!rows_.close()) {
    error = "cannot write '" + path + "': " + std::strerror(rows_.error());
    return false;
  }
  if (!quiet_)
    program_.report("", std::to_string(written) + " rows written to " + path + " (" + std::to_string(failed_) +
                            " failed the criteria: " + std::to_string(faults_) + " faults, " +
                            std::to_string(invalid_) + " invalid)");
  if (trajectory_errors_ > 0)
    program_.report("error: ",
                    std::to_string(trajectory_errors_) + " trajectory file" + (trajectory_errors_ > 1 ? "s" : "") +
                        " could not be written (the first: " + first_trajectory_error_ +
                        "); the rows are complete, and --rerun I --controller NAME prints a flight's command");
  if (interrupted(written))
    program_.report("interrupted: ", std::to_string(total_ - written) + " of " + std::to_string(total_) +
                                         " rows missing; --resume finishes them");
  return true;
}

}  // namespace bioquad::sim
