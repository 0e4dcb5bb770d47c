// Compares the firmware's float outputs (QEMU, examples/firmware) with the host's double outputs on the
// same recorded inputs (record.cpp), pair by pair. Definitions (replay_io.hpp, compare_run): `rel` is a
// channel's largest absolute difference over the run divided by the range of the host's signal over the
// run (floored at 1e-3 of the channel's full scale); `rel_fs` divides by the full scale instead.
//
// Checks (see docs/firmware.md, "Float against double", for the reasoning behind each bound):
//   - every pair: the same steps accepted/rejected, every output finite;
//   - every pair: the outer-loop channels (thrust, velocity command, angle command) within --outer (rel);
//   - the pairs named with --inner: the inner-loop channels (rotor speeds, torques) within their bound (rel_fs).
//
//   bioquad_fw_compare <host_outputs.bin> <fw_outputs.bin> --outer 1e-4 --inner bb-bsmc=1e-2 ...
#include <cstdlib>
#include <map>

#include "replay_io.hpp"

int main(int argc, char** argv) {
  using namespace bioquad_replay;
  if (argc < 3) {
    std::fprintf(stderr,
                 "usage: %s <host_outputs.bin> <fw_outputs.bin> [--outer <bound>] [--inner <pair>=<bound>]...\n",
                 argv[0]);
    return 2;
  }
  double outer_bound = -1;
  std::map<std::string, double> inner_bounds;
  for (int i = 3; i < argc; ++i) {
    const std::string flag = argv[i];
    if (i + 1 >= argc) {
      std::fprintf(stderr, "compare: %s needs a value\n", argv[i]);
      return 2;
    }
    const std::string value = argv[++i];
    bioquad::ControllerKind kind;
    const auto eq = value.find('=');
    if (flag == "--outer") {
      outer_bound = std::strtod(value.c_str(), nullptr);
    } else if (flag == "--inner" && eq != std::string::npos &&
               bioquad::parse_controller_kind(value.substr(0, eq).c_str(), kind)) {
      inner_bounds[value.substr(0, eq)] = std::strtod(value.c_str() + eq + 1, nullptr);
    } else {
      std::fprintf(stderr, "compare: bad argument '%s %s'\n", flag.c_str(), value.c_str());
      return 2;
    }
  }
  ReplayHeader hh, fh;
  std::vector<double> host;
  std::vector<float> fw;
  for (const std::string& err : {read_file(argv[1], hh, host, true), read_file(argv[2], fh, fw, true)}) {
    if (!err.empty()) {
      std::fprintf(stderr, "compare: %s\n", err.c_str());
      return 1;
    }
  }
  if (hh.steps != fh.steps) {
    std::fprintf(stderr, "compare: %u host steps, %u firmware steps\n", hh.steps, fh.steps);
    return 1;
  }
  const long steps = long(hh.steps);
  std::printf("compare: %ld steps per pair, float (firmware) against double (host), same inputs\n", steps);
  std::printf(
      "  rel = max|diff| / range of the double signal (floored at 1e-3 full scale); rel_fs = max|diff| / full scale;\n"
      "  rel_1ms = rel of 1 ms moving averages\n");
  bool ok = true;
  for (int p = 0; p < kPairs; ++p) {
    const std::string name = bioquad::controller_kinds[p].name;
    const double* h = &host[std::size_t(p) * steps * kOutputFields];
    const float* f = &fw[std::size_t(p) * steps * kOutputFields];
    long status_mismatch = 0;
    for (long k = 0; k < steps; ++k)
      if (double(f[k * kOutputFields + out_status]) != h[k * kOutputFields + out_status]) ++status_mismatch;
    const auto d = compare_run(h, f, steps);
    const auto inner = inner_bounds.find(name);
    std::printf("\n%-8s %-8s %10s %10s %10s %11s %11s %6s  %s\n", name.c_str(), "channel", "rel", "rel_fs", "rel_1ms",
                "max|diff|", "range", "step", "check");
    int worst = 0, worst_outer = -1, worst_inner = -1;
    bool pair_ok = status_mismatch == 0;
    for (int c = 0; c < kCompared; ++c) {
      const bool in = is_inner_loop(c);
      if (!(d[c].rel <= d[worst].rel)) worst = c;
      int& w = in ? worst_inner : worst_outer;
      if (w < 0 || !(d[c].rel <= d[w].rel)) w = c;
      std::string check;
      if (!in && outer_bound >= 0) {
        const bool pass = d[c].rel <= outer_bound;
        pair_ok = pair_ok && pass;
        check = std::string(pass ? "ok" : "FAIL") + " rel <= " + std::to_string(outer_bound);
      } else if (in && inner != inner_bounds.end()) {
        const bool pass = d[c].rel_fs <= inner->second;
        pair_ok = pair_ok && pass;
        check = std::string(pass ? "ok" : "FAIL") + " rel_fs <= " + std::to_string(inner->second);
      } else if (in) {
        check = "reported (not bounded)";
      }
      std::printf("%-8s %-8s %10.3g %10.3g %10.3g %11.3g %11.3g %6ld  %s\n", "", kOutputNames[c], d[c].rel, d[c].rel_fs,
                  d[c].rel_1ms, d[c].max_abs, d[c].range, d[c].worst_step, check.c_str());
    }
    ok = ok && pair_ok;
    std::printf(
        "result %s max_rel %.3g (%s) outer_max_rel %.3g (%s) inner_max_rel %.3g (%s) inner_max_rel_fs %.3g "
        "status_mismatches %ld %s\n",
        name.c_str(), d[worst].rel, kOutputNames[worst], d[worst_outer].rel, kOutputNames[worst_outer],
        d[worst_inner].rel, kOutputNames[worst_inner],
        [&] {
          double m = 0;
          for (int c = 0; c < kCompared; ++c)
            if (is_inner_loop(c)) m = std::max(m, d[c].rel_fs);
          return m;
        }(),
        status_mismatch, pair_ok ? "ok" : "FAIL");
  }
  std::printf("\ncompare: %s\n", ok ? "all checks passed" : "SOME CHECKS FAILED");
  return ok ? 0 : 1;
}
