// stewart-sweep: judges a control law over a grid of installations. Each cell
// is one scripted run of the real runtime on the simulated plant (engage, the
// paper's trajectory through the reference limiter, park; as `stewartd
// --trajectory paper --speed max`), its configuration the base file with the
// cell's keys written in and read by the real loader. Writes DIR/sweep.csv,
// prints the table and a summary, draws DIR/robustness.png, and with --check
// asserts the default law's targets.
//
// Exit codes: 0 done (and, with --check, every target met); 1 a target
// failed (--check) or a cell could not run or write its log; 2 bad usage or
// configuration (nothing was run).
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "stewart/common/programs.hpp"
#include "stewart/config/reader.hpp"
#include "stewart/control/factory.hpp"
#include "stewart/runtime/config.hpp"
#include "stewart/sweep/cell_config.hpp"
#include "stewart/sweep/grid.hpp"
#include "stewart/sweep/report.hpp"
#include "stewart/sweep/run_cell.hpp"
#include "stewart/sweep/targets.hpp"

using namespace stewart;
using namespace stewart::sweep;
namespace fs = std::filesystem;

namespace {

constexpr double kMinRate = 100.0, kMaxRate = 10000.0;  // the loader's [loop] rate_hz range
constexpr double kMaxPayload = 10.0;

struct UsageError {
  std::string message;
};

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

double parse_number(const std::string& option, const std::string& text) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc{} || end != text.data() + text.size() || !std::isfinite(v))
    throw UsageError{option + " " + text + ": not a number"};
  return v;
}

template <typename T>
void no_repeats(const std::string& option, const std::vector<T>& v, const std::vector<std::string>& text) {
  for (std::size_t i = 0; i < v.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (v[i] == v[j]) throw UsageError{option + ": " + text[i] + " is given twice"};
}

// The dimension lists given on the command line (empty: not given).
Dimensions parse_dimensions(const std::vector<std::string>& rates, const std::vector<std::string>& delays,
                            const std::vector<std::string>& payloads, const std::vector<std::string>& velocities,
                            const std::vector<std::string>& noises, const std::vector<std::string>& controllers,
                            const std::vector<std::string>& feedforwards, const std::vector<std::string>& coms) {
  Dimensions d;
  for (const std::string& t : rates) {
    const double v = parse_number("--rates", t);
    if (!(v >= kMinRate && v <= kMaxRate)) throw UsageError{"--rates " + t + ": must be in [100, 10000] Hz (the loader's [loop] rate_hz)"};
    d.rates_hz.push_back(v);
  }
  no_repeats("--rates", d.rates_hz, rates);
  for (const std::string& t : delays) {
    int v = 0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (t.empty() || ec != std::errc{} || end != t.data() + t.size())
      throw UsageError{"--delays " + t + ": not a whole number of cycles"};
    if (v < 0 || v > sim::SensorConfig::kMaxLatency)
      throw UsageError{"--delays " + t + ": must be in [0, " + std::to_string(sim::SensorConfig::kMaxLatency) +
                       "] cycles ([sim.sensor] latency_cycles, [controller] feedback_delay_cycles)"};
    d.delays.push_back(v);
  }
  no_repeats("--delays", d.delays, delays);
  for (const std::string& t : payloads) {
    const double v = parse_number("--payloads", t);
    if (!(v > 0.0 && v <= kMaxPayload)) throw UsageError{"--payloads " + t + ": must be in (0, 10] (a factor on the platform's mass and inertia)"};
    d.payloads.push_back(v);
  }
  no_repeats("--payloads", d.payloads, payloads);
  for (const std::string& t : velocities) {
    if (t == "exact")
      d.velocities.push_back(sim::VelocitySource::kExact);
    else if (t == "estimated")
      d.velocities.push_back(sim::VelocitySource::kEstimated);
    else
      throw UsageError{"--velocity " + t + ": must be exact or estimated"};
  }
  no_repeats("--velocity", d.velocities, velocities);
  for (const std::string& t : noises) {
    const auto v = parse_noise(t);
    if (!v) throw UsageError{"--noise " + t + ": must be none or a positive number followed by um (e.g. 2um)"};
    d.noises_um.push_back(*v);
  }
  no_repeats("--noise", d.noises_um, noises);
  const std::vector<std::string>& names = control::controller_names();
  for (const std::string& t : controllers)
    if (std::find(names.begin(), names.end(), t) == names.end())
      throw UsageError{"--controllers " + t + ": must be one of " + join(names)};
  d.controllers = controllers;
  no_repeats("--controllers", d.controllers, controllers);
  for (const std::string& t : feedforwards)
    if (std::find(std::begin(kFeedforwards), std::end(kFeedforwards), t) == std::end(kFeedforwards))
      throw UsageError{"--feedforward " + t + ": must be model or decentralised"};
  d.feedforwards = feedforwards;
  no_repeats("--feedforward", d.feedforwards, feedforwards);
  for (const std::string& t : coms) {
    const double v = parse_number("--com", t);
    if (!(std::abs(v) <= 1.0)) throw UsageError{"--com " + t + ": must be in [-1, 1] m (the plant's centre of mass forward of the platform origin)"};
    d.coms_m.push_back(v);
  }
  no_repeats("--com", d.coms_m, coms);
  return d;
}

// --grid reduced with lists: each value must occur in the reduced grid.
void check_in_reduced(const Dimensions& d) {
  const std::vector<Cell> r = reduced_grid();
  const auto has = [&](auto pred) { return std::any_of(r.begin(), r.end(), pred); };
  for (double v : d.rates_hz)
    if (!has([v](const Cell& c) { return std::abs(c.rate_hz - v) < 1e-9; }))
      throw UsageError{"--rates " + rate_text(v) + ": no cell of the reduced grid has this rate (it has 250, 500, 1000, 2000)"};
  for (int v : d.delays)
    if (!has([v](const Cell& c) { return c.delay_cycles == v; }))
      throw UsageError{"--delays " + std::to_string(v) + ": no cell of the reduced grid has this delay (it has 0, 1, 2, 3)"};
  for (double v : d.payloads)
    if (!has([v](const Cell& c) { return std::abs(c.payload_scale - v) < 1e-9; }))
      throw UsageError{"--payloads " + config::format_number(v) + ": no cell of the reduced grid has this payload (it has 0.8, 1.0, 1.3, 1.6)"};
  for (double v : d.noises_um)
    if (!has([v](const Cell& c) { return std::abs(c.noise_um - v) < 1e-9; }))
      throw UsageError{"--noise " + noise_name(v) + ": no cell of the reduced grid has this noise (it has none, 2um)"};
  for (const std::string& v : d.controllers)
    if (!has([&v](const Cell& c) { return c.controller == v; }))
      throw UsageError{"--controllers " + v + ": no cell of the reduced grid has this law (it has proposed, pid)"};
  for (const std::string& v : d.feedforwards)
    if (!has([&v](const Cell& c) { return c.feedforward == v; }))
      throw UsageError{"--feedforward " + v + ": no cell of the reduced grid has this feedforward (it has model, decentralised)"};
  for (double v : d.coms_m)
    if (!has([v](const Cell& c) { return std::abs(c.com_m - v) < 1e-9; }))
      throw UsageError{"--com " + config::format_number(v) + ": no cell of the reduced grid has this centre of mass (it has 0, 0.3)"};
}

// DIR/logs/<this>.csv: "rate1000_delay1_payload1.00_exact_none_proposed_model".
std::string log_name(const Cell& c) {
  return "rate" + rate_text(c.rate_hz) + "_delay" + std::to_string(c.delay_cycles) + "_payload" + payload_text(c.payload_scale) + "_" +
         (c.com_m != 0.0 ? "_com" + config::format_number(c.com_m) : std::string()) + "_" + sim::to_string(c.velocity) + "_" +
         noise_name(c.noise_um) + "_" + c.controller + "_" + c.feedforward;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "stewart-sweep: judges a control law over a grid of installations (loop rate, feedback delay, payload, velocity\n"
      "source, sensor noise). Each cell is one scripted run of the real runtime on the simulated plant, as `stewartd\n"
      "--trajectory paper --speed max` makes it: engage, the paper's trajectory through the reference limiter, park.\n"
      "A cell's configuration is the base file (--config) with these keys written into it and read by stewartd's loader\n"
      "(so every default it derives from the rate and the delay applies):\n"
      "  [loop] rate_hz = RATE;  [sim.sensor] latency_cycles = D, velocity = exact|estimated, position_noise = N e-6,\n"
      "  velocity_noise = N e-3 (exact velocity only; 0 otherwise), seed = FNV-1a of the cell's key (the same in every\n"
      "  grid);  [controller] name = LAW, feedforward = model|decentralised, feedback_delay_cycles = D (the controller is\n"
      "  told the delay);  and [watchdog]\n"
      "  feedback_timeout = (D + 2) periods where the base's is shorter (else a delayed sample would read stale, or the\n"
      "  loader refuse the rate; the summary counts these cells).\n"
      "The payload scales the PLANT's platform mass and inertia only (not the legs'); the runtime and its controller keep\n"
      "the nominal platform; --com moves the PLANT's platform centre of mass forward alike. A cell that has not parked after --max-sim-seconds is a \"timeout\".\n"
      "\n"
      "Per cell (every cycle, from a cycle observer): max_dq_mm = the runtime's max |dq| while tracking (against the\n"
      "measured lengths, stewartd's figure); max_dq_true_mm = max |q_ref - the plant's true length| over the same cycles;\n"
      "max_eps_mm = max |eps_i| over them; force_step_rms_n / force_step_max_n = over the cycles in ENGAGING, ENGAGED,\n"
      "PARKING or SAFE_STOP whose previous cycle also wrote forces, the largest |tau_i(k) - tau_i(k-1)| of the six legs,\n"
      "its RMS and max; saturated_ms = tracking time with some leg's force at the force limit (the reference asks for\n"
      "more than the actuators give: no law follows it there); payload_ratio = the platform mass the payload's online\n"
      "identification had found by the end of ENGAGING over the plant's (0: not identified), com_error_mm = how far its\n"
      "centre of mass then was from the plant's; fault = none, the latched fault, or timeout.\n"
      "\n"
      "Writes DIR/sweep.csv with the columns\n  " +
      std::string(kCsvHeader) +
      "\nprints the same table (aligned, with tau_ms) and a one-line summary, and writes\n" +
      figure_description() +
      "\n"
      "\n"
      "--grid full (the default): the product of the lists below; by default rates 250,500,1000,2000, delays 0,1,2,3,\n"
      "payloads 0.8,1.0,1.3,1.6, velocity exact,estimated, noise none,2um, controllers proposed,pid, feedforward\n"
      "model,decentralised, centre of mass 0,0.3 m forward (2048 cells).\n"
      "--grid reduced (what CTest's sweep_reduced runs, ~40 s of CPU): " +
      reduced_grid_description() +
      ".\nWith --grid reduced the lists select among its cells.\n"
      "\n" +
      targets_description() +
      "\n"
      "\n"
      "Exit codes: 0 done (with --check: every target met), 1 a target failed (--check) or a cell could not run,\n"
      "2 bad usage or configuration (nothing was run)."};
  std::string out_dir;
  std::string config_path = stewart::default_config_file();
  std::string grid = "full";
  std::vector<std::string> rates, delays, payloads, velocities, noises, controllers, feedforwards, coms;
  unsigned jobs = std::max(1u, std::thread::hardware_concurrency());
  bool check_targets = false;
  bool logs = false;
  double max_sim_seconds = 120.0;
  app.add_option("--out", out_dir, "Output directory (created): sweep.csv, robustness.png, and logs/ with --logs")->required();
  app.add_option("--config", config_path, std::string("Base configuration (stewartd's TOML)") + stewart::default_config_help());
  app.add_option("--grid", grid, "full or reduced (see above)")->capture_default_str()->check(CLI::IsMember({"full", "reduced"}));
  app.add_option("--rates", rates, "Loop rates [Hz], comma-separated, each in [100, 10000] and dividing the plant's rate")->delimiter(',');
  app.add_option("--delays", delays, "Feedback delays [cycles], comma-separated, each in [0, 16]")->delimiter(',');
  app.add_option("--payloads", payloads, "Factors on the plant's platform mass and inertia, comma-separated, each in (0, 10]")->delimiter(',');
  app.add_option("--velocity", velocities, "Velocity sources, comma-separated: exact, estimated")->delimiter(',');
  app.add_option("--noise", noises, "Sensor noise, comma-separated: none, or Num followed by um (Num um position, Num mm/s velocity)")
      ->delimiter(',');
  app.add_option("--controllers", controllers, "Control laws, comma-separated: " + join(control::controller_names()))->delimiter(',');
  app.add_option("--feedforward", feedforwards, "Feedforwards ([controller] feedforward), comma-separated: model, decentralised")
      ->delimiter(',');
  app.add_option("--com", coms, "The plant's platform centre of mass forward of its origin [m], comma-separated, each in [-1, 1] (the "
                 "controller's stays centred)")
      ->delimiter(',');
  app.add_option("--jobs", jobs, "Cells run at once (threads); default: the hardware's concurrency")
      ->capture_default_str()
      ->check(CLI::Range(1u, 1024u));
  app.add_flag("--check", check_targets, "Assert the default law's targets (above); exit 1 listing every failed cell and bound");
  app.add_flag("--logs", logs, "Write the runtime's CSV log of every cycle of every cell into DIR/logs/ (~50 MB per cell at 1 kHz)");
  app.add_option("--max-sim-seconds", max_sim_seconds, "Cap on a cell's simulated time; a cell still running then is a timeout")
      ->capture_default_str()
      ->check(CLI::Range(50.0, 3600.0));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }

  // 1. The cells.
  std::vector<Cell> cells;
  try {
    const Dimensions given = parse_dimensions(rates, delays, payloads, velocities, noises, controllers, feedforwards, coms);
    if (grid == "reduced") {
      check_in_reduced(given);
      cells = filter(reduced_grid(), given);
    } else {
      Dimensions d = full_dimensions();
      if (!given.rates_hz.empty()) d.rates_hz = given.rates_hz;
      if (!given.delays.empty()) d.delays = given.delays;
      if (!given.payloads.empty()) d.payloads = given.payloads;
      if (!given.velocities.empty()) d.velocities = given.velocities;
      if (!given.noises_um.empty()) d.noises_um = given.noises_um;
      if (!given.controllers.empty()) d.controllers = given.controllers;
      if (!given.feedforwards.empty()) d.feedforwards = given.feedforwards;
      if (!given.coms_m.empty()) d.coms_m = given.coms_m;
      cells = product(d);
    }
  } catch (const UsageError& e) {
    std::fprintf(stderr, "stewart-sweep: %s\nRun with --help for more information.\n", e.message.c_str());
    return 2;
  }
  if (cells.empty()) {
    std::fprintf(stderr, "stewart-sweep: no cell of the reduced grid has all the values given\n");
    return 2;
  }

  // 2. The base configuration and every cell's, before anything runs.
  const config::LoadResult<BaseConfig> base = load_base(config_path);
  if (!base.ok()) {
    for (const std::string& e : base.errors) std::fprintf(stderr, "%s\n", e.c_str());
    std::fprintf(stderr, "stewart-sweep: %zu error(s) in %s; nothing was run\n", base.errors.size(), config_path.c_str());
    return 2;
  }
  for (const std::string& n : base.value->notes) std::fprintf(stderr, "stewart-sweep: note: %s\n", n.c_str());
  std::vector<CellConfig> configs;
  configs.reserve(cells.size());
  std::vector<std::string> errors;
  std::set<std::string> seen;
  for (const Cell& c : cells) {
    configs.push_back(make_cell_config(*base.value, c));
    for (const std::string& e : configs.back().errors)
      if (seen.insert(e).second) errors.push_back(e);
  }
  if (!errors.empty()) {
    constexpr std::size_t kShown = 20;
    for (std::size_t i = 0; i < std::min(errors.size(), kShown); ++i) std::fprintf(stderr, "%s\n", errors[i].c_str());
    if (errors.size() > kShown) std::fprintf(stderr, "... and %zu more\n", errors.size() - kShown);
    std::fprintf(stderr, "stewart-sweep: cells cannot be configured from %s; nothing was run\n", config_path.c_str());
    return 2;
  }
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (!ec && logs) fs::create_directories(fs::path(out_dir) / "logs", ec);
  if (ec) {
    std::fprintf(stderr, "stewart-sweep: --out %s: cannot create the directory: %s\n", out_dir.c_str(), ec.message().c_str());
    return 2;
  }

  // 3. The cells, on `jobs` threads; each owns every object of its run.
  const unsigned n_jobs = std::min<unsigned>(jobs, static_cast<unsigned>(cells.size()));
  std::fprintf(stderr, "stewart-sweep: %zu cells (%s grid) on %u jobs, base %s\n", cells.size(), grid.c_str(), n_jobs, config_path.c_str());
  std::vector<CellResult> results(cells.size());
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  std::mutex print;
  const auto wall0 = std::chrono::steady_clock::now();
  const auto worker = [&] {
    for (std::size_t i = next++; i < cells.size(); i = next++) {
      RunOptions opt;
      opt.max_sim_seconds = max_sim_seconds;
      if (logs) opt.log_path = (fs::path(out_dir) / "logs" / (log_name(cells[i]) + ".csv")).string();
      results[i] = run_cell(cells[i], configs[i], opt);
      const CellResult& r = results[i];
      const std::lock_guard<std::mutex> lock(print);
      std::fprintf(stderr, "  [%3zu/%zu] %-70s %s, max|dq| %.3f mm, step RMS %.0f N (%.1f s wall, %.2f s CPU)\n", ++done, cells.size(), cells[i].key().c_str(),
                   r.error.empty() ? r.fault.c_str() : ("ERROR " + r.error).c_str(), r.m.max_dq_mm, r.m.force_step_rms_n, r.wall_seconds, r.cpu_seconds);
    }
  };
  std::vector<std::thread> threads;
  for (unsigned j = 0; j < n_jobs; ++j) threads.emplace_back(worker);
  for (std::thread& t : threads) t.join();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

  // 4. CSV, table, summary, figure, check.
  const std::string csv = (fs::path(out_dir) / "sweep.csv").string();
  const std::string csv_error = write_csv(csv, results);
  print_table(stdout, results, check_targets);

  std::size_t faults = 0, faults_default = 0, timeouts = 0, raised = 0, failed_runs = 0;
  double cpu_min = 1e300, cpu_max = 0.0, cpu_sum = 0.0, worst_mismatch = 0.0;
  for (const CellResult& r : results) {
    if (!r.error.empty()) {
      ++failed_runs;
      std::fprintf(stderr, "stewart-sweep: %s: %s\n", r.cell.key().c_str(), r.error.c_str());
    }
    if (r.fault != "none") {
      ++faults;
      if (asserted(r.cell)) ++faults_default;
    }
    if (!r.finished) ++timeouts;
    if (r.feedback_timeout_raised) ++raised;
    cpu_min = std::min(cpu_min, r.cpu_seconds);
    cpu_max = std::max(cpu_max, r.cpu_seconds);
    cpu_sum += r.cpu_seconds;
    worst_mismatch = std::max(worst_mismatch, r.worst_time_mismatch_s);
  }
  std::printf("\nstewart-sweep: %zu cells, %zu faults (%zu of the default law), %zu did not finish; wall %.1f s on %u jobs "
              "(CPU %.1f s: a cell %.2f-%.2f s)",
              results.size(), faults, faults_default, timeouts, wall, n_jobs, cpu_sum, cpu_min, cpu_max);
  if (raised > 0) std::printf("; [watchdog] feedback_timeout raised to (d + 2) periods in %zu cells", raised);
  std::printf("\n");
  if (worst_mismatch > 1e-9)
    std::printf("stewart-sweep: WARNING: the plant's time differed from the cycle's by up to %.3g s when observed\n", worst_mismatch);
  if (csv_error.empty())
    std::printf("table: %s\n", csv.c_str());
  else
    std::fprintf(stderr, "stewart-sweep: %s\n", csv_error.c_str());
  const FigureResult fig = write_figure(out_dir, results);
  std::printf("%s\n", fig.message.c_str());

  int rc = (failed_runs > 0 || !csv_error.empty()) ? 1 : 0;
  if (check_targets) {
    std::size_t asserted_cells = 0, failed_cells = 0, failed_bounds = 0;
    std::string lines;
    for (const CellResult& r : results) {
      if (!asserted(r.cell)) continue;
      ++asserted_cells;
      const std::vector<Failure> f = check(r);
      if (f.empty()) continue;
      ++failed_cells;
      failed_bounds += f.size();
      for (const Failure& x : f) lines += "  FAIL " + r.cell.key() + ": " + x.text + "\n";
    }
    // The tracking targets, reported: met, or missed by how much.
    std::size_t with_target = 0, target_met = 0;
    std::string missed;
    for (const CellResult& r : results) {
      if (!asserted(r.cell)) continue;
      const auto t = dq_bound_mm(r.cell);
      if (!t) continue;
      ++with_target;
      if (r.fault == "none" && r.m.max_dq_mm <= *t) {
        ++target_met;
      } else {
        char buf[256];
        std::snprintf(buf, sizeof buf, "  (target) %s: max_dq_mm %.3f, target %g mm, assured %.3g mm\n", r.cell.key().c_str(),
                      r.m.max_dq_mm, *t, dq_assured_mm(r.cell).value_or(0.0));
        missed += buf;
      }
    }
    std::printf("\ntargets (max |dq| of issue 11, reported): met in %zu of the %zu cells that have one%s\n%s", target_met, with_target,
                missed.empty() ? "" : "; missed:", missed.c_str());
    // The model feedforward's targets: met, or out of reach (the force limit).
    std::size_t model_cells = 0, model_met = 0;
    std::string out_of_reach, estimated_missed;
    for (const CellResult& r : results) {
      const auto t = dq_model_target_mm(r.cell);
      if (!t) continue;
      ++model_cells;
      if (r.fault == "none" && r.m.max_dq_mm <= *t) {
        ++model_met;
      } else if (r.m.saturated_ms <= 0.0 && r.cell.velocity == sim::VelocitySource::kEstimated) {
        char buf[320];
        std::snprintf(buf, sizeof buf, "  (estimated velocity, reported) %s: max_dq_mm %.3f, target %.3g mm\n", r.cell.key().c_str(),
                      r.m.max_dq_mm, *t);
        estimated_missed += buf;
      } else if (r.m.saturated_ms > 0.0) {
        char buf[320];
        std::snprintf(buf, sizeof buf, "  (out of reach) %s: max_dq_mm %.3f, target %.3g mm; a leg at the force limit for %.0f ms\n",
                      r.cell.key().c_str(), r.m.max_dq_mm, *t, r.m.saturated_ms);
        out_of_reach += buf;
      }
    }
    if (model_cells > 0)
      std::printf("\ntargets of the model feedforward (asserted with measured velocity where no leg reached the force limit): met in %zu of the %zu cells%s\n%s",
                  model_met, model_cells, out_of_reach.empty() ? "" : "; out of reach:", out_of_reach.c_str());
    if (!estimated_missed.empty())
      std::printf("missed with an estimated velocity (reported: the observer lags):\n%s", estimated_missed.c_str());
    std::string reported;
    std::size_t n_reported = 0;
    for (const CellResult& r : results)
      if (!asserted(r.cell) && r.fault != "none") {
        ++n_reported;
        reported += "  (not asserted) " + r.cell.key() + ": fault " + r.fault + "\n";
      }
    if (failed_cells == 0) {
      std::printf("\ncheck: passed: no fault, every force-step bound and every assured |dq| bound met in the %zu cells of the default law\n",
                  asserted_cells);
    } else {
      std::printf("\ncheck: FAILED: %zu of the %zu cells of the default law fail %zu bounds:\n%s", failed_cells, asserted_cells,
                  failed_bounds, lines.c_str());
      rc = 1;
    }
    if (n_reported > 0) std::printf("check: reported, not asserted: %zu cells of other laws faulted:\n%s", n_reported, reported.c_str());
  }
  return rc;
}
