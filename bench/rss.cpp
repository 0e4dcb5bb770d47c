// bioquad_bench_rss COMMAND [ARGS...]: runs COMMAND and prints `wall_s max_rss_kib exit` on stdout.
//
// Peak memory is the child's ru_maxrss from wait4. It is measured from this small launcher rather than
// from Python because a forked child's ru_maxrss also counts the pages it shared with its parent before
// exec (a Python parent adds ~16 MiB to every figure); forked from this process it adds about 1 MiB at most.
#include <chrono>
#include <cstdio>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bioquad_bench_rss COMMAND [ARGS...]\n");
    return 2;
  }
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid < 0) return 2;
  if (pid == 0) {
    ::execvp(argv[1], argv + 1);
    ::_exit(127);
  }
  int status = 0;
  rusage usage{};
  if (::wait4(pid, &status, 0, &usage) != pid) return 2;
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  std::printf("%.6f %ld %d\n", wall_s, usage.ru_maxrss, code);
  return 0;
}
