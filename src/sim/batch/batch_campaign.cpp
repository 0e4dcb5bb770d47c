// Campaigns on the batched engine (batch.hpp, docs/campaign.md "Engines"): a group of a campaign's flights
// of one controller, the ones the engine accepts in lanes with every summary metric, the others on the
// single-drone simulator.
#include <bioquad/sim/batch.hpp>

#include <bioquad/sim/csv.hpp>
#include <bioquad/sim/external_controller.hpp>
#include <bioquad/sim/output.hpp>

#include <cstring>
#include <memory>

namespace bioquad::sim {

namespace {

/// Flies one accepted flight alone with its trajectory CSV (the same numbers as in its lane group); the
/// row, or none if the file could not be opened (then the caller's row stands).
std::optional<FlightRow> fly_with_trajectory(const Campaign& c, const FlightSample& f, const Scenario& s,
                                             std::size_t ci, const CampaignRun& run) {
  std::string error;
  const std::string path = trajectory_path(c, run.trajectory_dir, f.flight, ci);
  std::optional<OutputFile> file = OutputFile::create(path, error);
  if (!file) {
    if (run.on_trajectory_error) run.on_trajectory_error(error);
    return std::nullopt;
  }
  BufferedWriter out(file->fd());
  CsvWriter csv(out, s);
  BatchOptions options;
  options.observers = {&csv};
  const BatchRun flown = std::move(run_batch({s}, options).front());
  FlightRow row = flight_row(c, f, ci, flown.result, flown.metrics, Engine::batch, run.engine);
  if (!csv.finish(row.result)) error = "cannot write '" + path + "': " + std::strerror(out.error());
  if (error.empty()) file->commit(error);
  if (!error.empty() && run.on_trajectory_error) run.on_trajectory_error(error);
  return row;
}

}  // namespace

void fly_campaign_group(const Campaign& c, std::size_t ci, const std::vector<FlightSample>& flights,
                        const CampaignRun& run, std::vector<FlightRow>& rows) {
  rows.assign(flights.size(), FlightRow{});
  std::vector<Scenario> lanes;
  std::vector<std::size_t> which;
  for (std::size_t i = 0; i < flights.size(); ++i) {
    std::string why;
    std::optional<Scenario> s = flight_scenario(c, flights[i], ci, why);
    if (s && !batch_unsupported(*s)) {
      lanes.push_back(std::move(*s));
      which.push_back(i);
    } else {
      rows[i] = fly_campaign_flight(c, flights[i].flight, ci, run);  // invalid, or the simulator's
    }
  }
  if (lanes.empty()) return;
  // Every trajectory: each flight's CSV writer sees its samples in the lane group itself.
  struct Trajectory {
    std::string path;
    OutputFile file;
    BufferedWriter out;
    CsvWriter csv;
    Trajectory(std::string p, OutputFile f, const Scenario& s)
        : path(std::move(p)), file(std::move(f)), out(file.fd()), csv(out, s) {}
  };
  std::vector<std::unique_ptr<Trajectory>> files(lanes.size());
  BatchOptions options;
  if (run.trajectories == Trajectories::all) {
    options.observers.assign(lanes.size(), nullptr);
    for (std::size_t j = 0; j < lanes.size(); ++j) {
      std::string error;
      const std::string path = trajectory_path(c, run.trajectory_dir, flights[which[j]].flight, ci);
      std::optional<OutputFile> file = OutputFile::create(path, error);
      if (!file) {
        if (run.on_trajectory_error) run.on_trajectory_error(error);
        continue;
      }
      files[j] = std::make_unique<Trajectory>(path, std::move(*file), lanes[j]);
      options.observers[j] = &files[j]->csv;
    }
  }
  const std::vector<BatchRun> flown = run_batch(lanes, options);
  for (std::size_t j = 0; j < lanes.size(); ++j) {
    const std::size_t i = which[j];
    rows[i] = flight_row(c, flights[i], ci, flown[j].result, flown[j].metrics, Engine::batch, run.engine);
    if (Trajectory* t = files[j].get()) {
      std::string error;
      if (!t->csv.finish(rows[i].result)) error = "cannot write '" + t->path + "': " + std::strerror(t->out.error());
      if (error.empty()) t->file.commit(error);
      if (!error.empty() && run.on_trajectory_error) run.on_trajectory_error(error);
    } else if (run.trajectories == Trajectories::failed && !rows[i].pass) {
      if (std::optional<FlightRow> again = fly_with_trajectory(c, flights[i], lanes[j], ci, run)) rows[i] = *again;
    }
  }
}

std::optional<std::string> batch_campaign_unsupported(const Campaign& c) {
  std::optional<std::string> first;
  for (const CampaignController& k : c.controllers) {
    Scenario s = c.scenario;
    set_controller_by_name(s, k.name);
    s.control_rate_hz = k.control_rate_hz;
    const std::optional<std::string> why = batch_unsupported(s);
    if (!why) return std::nullopt;
    if (!first) first = k.name + ": " + *why;
  }
  return first;
}

}  // namespace bioquad::sim
