// starcal simulate: a simulated turntable campaign, a validation set and the
// truth for one of the sensor presets (ground/sim/include/starcal/ground/sim/simulator.hpp);
// for the thermal preset one campaign per plateau temperature; for the orbit
// preset also the sky frames of the sensor on orbit (orbit_simulator.hpp).
#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>
#include <string_view>
#include <vector>

#include "command.hpp"
#include "starcal/ground/io/atomic_file.hpp"
#include "starcal/ground/sim/orbit_simulator.hpp"
#include "starcal/ground/sim/simulator.hpp"

namespace {

struct SimulateArgs {
  std::string out;
  std::string preset = "paper";
  std::uint64_t seed = 1;
  int lattice = 0;
  int frames = 0;
  int validation_points = -1;
  bool scan = false;
  int scan_steps = 12;
  int scan_frames = 10;
  std::vector<int> temperatures;
  std::vector<int> validation_temperatures;
  // The orbit preset's options; 0 / NaN: not given (the preset's default).
  int sky_frames = 0;
  int holdout_frames = -1;
  double focal_change_ppm = std::nan("");
  double magnitude_limit = std::nan("");
};

/// Whether any of the orbit preset's own options was given.
bool orbit_options_given(const SimulateArgs& a) {
  return a.sky_frames != 0 || a.holdout_frames >= 0 || !std::isnan(a.focal_change_ppm) ||
         !std::isnan(a.magnitude_limit);
}

/// The scan of --scan, checked; its rows in `csv`, its truth in `truth_doc`.
std::size_t simulate_scan_rows(const SimulateArgs& a, const starcal::ground::SensorModel& sensor,
                               const starcal::ground::SimulationConfig& cfg, const std::string& comment,
                               nlohmann::json& truth_doc, std::string& csv) {
  using namespace starcal::ground;
  if (a.scan_steps < 2) throw starcal::app::CommandError("simulate: --scan-steps must be at least 2");
  if (a.scan_frames < 2) throw starcal::app::CommandError("simulate: --scan-frames must be at least 2");
  ScanConfig sc;
  sc.steps = a.scan_steps;
  sc.frames = a.scan_frames;
  SimulatedScan scan = simulate_scan(sensor, cfg, sc);
  // A thermal sensor is scanned at its reference temperature, and its rows say so.
  if (sensor.thermal.enabled) {
    for (auto& r : scan.rows) r.temperature_c = sensor.thermal.reference_c;
  }
  csv = rows_to_csv(scan.rows, comment + ": sub-pixel scan, one row per frame");
  truth_doc["scan"] = scan_truth_json(sensor, scan);
  return scan.rows.size();
}

std::string list_c(const std::vector<int>& temperatures) {
  std::string s;
  for (int t : temperatures) s += (s.empty() ? "" : ", ") + std::to_string(t);
  return s + " C";
}

/// The thermal preset: a campaign per plateau, one validation set over the
/// validation temperatures, the truth at every temperature; all as one set.
void run_thermal(const SimulateArgs& a, starcal::ground::SimulationConfig cfg,
                 const starcal::ground::SensorModel& sensor) {
  using namespace starcal::ground;
  if (!a.temperatures.empty()) cfg.plateau_c = a.temperatures;
  if (!a.validation_temperatures.empty()) cfg.validation_c = a.validation_temperatures;
  ThermalSimulation sim;
  try {
    sim = simulate_thermal(sensor, cfg);
  } catch (const std::invalid_argument& e) {
    throw starcal::app::CommandError(e.what());
  }
  const std::string comment = "starcal simulate --preset " + a.preset + " --seed " + std::to_string(a.seed);
  std::vector<FileRole> outputs;
  std::vector<std::string> texts;
  for (std::size_t k = 0; k < sim.plateau_c.size(); ++k) {
    const int t = sim.plateau_c[k];
    outputs.push_back({std::filesystem::path(a.out) / thermal_campaign_file_name(t),
                       "campaign at " + std::to_string(t) + " C"});
    texts.push_back(rows_to_csv(sim.plateaus[k], comment + ": plateau at " + std::to_string(t) +
                                                     " C, one row per frame"));
  }
  outputs.push_back({std::filesystem::path(a.out) / "validation.csv", "validation set"});
  texts.push_back(rows_to_csv(sim.validation, comment + ": validation at " + list_c(sim.validation_c) +
                                                  ", one row per point (mean of " + std::to_string(cfg.frames) +
                                                  " frames)"));
  nlohmann::json truth_doc = thermal_truth_json(sim);
  std::string scan_csv;
  std::size_t scan_frames = 0;
  if (a.scan) scan_frames = simulate_scan_rows(a, sensor, cfg, comment, truth_doc, scan_csv);
  outputs.push_back({std::filesystem::path(a.out) / "truth.json", "truth"});
  texts.push_back(truth_doc.dump(2) + "\n");
  if (a.scan) {
    outputs.push_back({std::filesystem::path(a.out) / "scan.csv", "scan"});
    texts.push_back(scan_csv);
  }
  std::error_code ec;
  std::filesystem::create_directories(a.out, ec);
  if (ec) throw starcal::app::CommandError(a.out + ": cannot create: " + ec.message());
  StagedOutputs set({}, outputs);
  for (std::size_t k = 0; k < outputs.size(); ++k) set.stage(outputs[k].path, std::string_view(texts[k]));
  set.commit();
  std::cout << "wrote";
  for (std::size_t k = 0; k < sim.plateau_c.size(); ++k) {
    std::cout << " " << outputs[k].path.string() << " (" << sim.plateaus[k].size() << " frames),";
  }
  std::cout << " " << outputs[sim.plateau_c.size()].path.string() << " (" << sim.validation.size() << " points at "
            << list_c(sim.validation_c) << "), " << (std::filesystem::path(a.out) / "truth.json").string();
  if (a.scan) std::cout << ", " << outputs.back().path.string() << " (" << scan_frames << " frames)";
  std::cout << "\n";
}

/// The orbit preset: the pre-launch turntable campaign and validation set
/// (the paper preset's sensor), the sky frames on orbit with the changed
/// optics (fit and holdout, with and without the velocity columns) and the
/// truth of both; all as one set.
void run_orbit(const SimulateArgs& a, const starcal::ground::SimulationConfig& cfg,
               const starcal::ground::SensorModel& sensor) {
  using namespace starcal::ground;
  const SimulatedCampaign ground = simulate(sensor, cfg);
  OrbitConfig oc;
  oc.seed = a.seed;
  if (a.sky_frames != 0) oc.fit_frames = a.sky_frames;
  if (a.holdout_frames >= 0) oc.holdout_frames = a.holdout_frames;
  if (!std::isnan(a.focal_change_ppm)) oc.change.focal_ppm = a.focal_change_ppm;
  if (!std::isnan(a.magnitude_limit)) oc.magnitude_limit = a.magnitude_limit;
  OrbitSimulation sky;
  try {
    sky = simulate_orbit(sensor, oc, bright_star_list());
  } catch (const std::invalid_argument& e) {
    throw starcal::app::CommandError(e.what());
  }
  const std::string comment = "starcal simulate --preset " + a.preset + " --seed " + std::to_string(a.seed);
  const std::filesystem::path dir(a.out);
  std::vector<FileRole> outputs = {{dir / "campaign.csv", "campaign"},
                                   {dir / "validation.csv", "validation set"},
                                   {dir / "observations.csv", "sky observations"},
                                   {dir / "observations_no_velocity.csv", "sky observations without velocity"},
                                   {dir / "holdout.csv", "sky holdout observations"},
                                   {dir / "truth.json", "truth"}};
  nlohmann::json truth_doc = truth_json(ground);
  truth_doc["orbit"] = orbit_truth_json(sky);
  std::vector<std::string> texts = {
      rows_to_csv(ground.campaign, comment + ": pre-launch turntable campaign, one row per frame"),
      rows_to_csv(ground.validation, comment + ": pre-launch validation, one row per point (mean of " +
                                         std::to_string(cfg.frames) + " frames)"),
      observations_to_csv(sky, sky.fit, true, comment + ": on orbit, fit frames, one row per star and frame"),
      observations_to_csv(sky, sky.fit, false,
                          comment + ": on orbit, the fit frames without the observer velocity"),
      observations_to_csv(sky, sky.holdout, true, comment + ": on orbit, holdout frames, one row per star and frame")};
  std::string scan_csv;
  if (a.scan) (void)simulate_scan_rows(a, sensor, cfg, comment, truth_doc, scan_csv);
  texts.push_back(truth_doc.dump(2) + "\n");
  if (a.scan) {
    outputs.push_back({dir / "scan.csv", "scan"});
    texts.push_back(scan_csv);
  }
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw starcal::app::CommandError(dir.string() + ": cannot create: " + ec.message());
  StagedOutputs set({}, outputs);
  for (std::size_t k = 0; k < outputs.size(); ++k) set.stage(outputs[k].path, std::string_view(texts[k]));
  set.commit();
  std::cout << "wrote " << outputs[0].path.string() << " (" << ground.campaign.size() << " frames), "
            << outputs[1].path.string() << " (" << ground.validation.size() << " points), "
            << outputs[2].path.string() << " and " << outputs[3].path.string() << " (" << sky.fit.size()
            << " stars in " << oc.fit_frames << " frames), " << outputs[4].path.string() << " ("
            << sky.holdout.size() << " stars in " << oc.holdout_frames << " frames), " << outputs[5].path.string();
  if (a.scan) std::cout << ", " << outputs.back().path.string();
  std::cout << "\n";
}

void run(const SimulateArgs& a) {
  using namespace starcal::ground;
  SimulationConfig cfg = preset_config(a.preset);
  const SensorModel sensor = preset_sensor(a.preset);
  cfg.seed = a.seed;
  if (!sensor.thermal.enabled && (!a.temperatures.empty() || !a.validation_temperatures.empty())) {
    throw starcal::app::CommandError("simulate: --temperatures and --validation-temperatures are for the thermal "
                                     "preset, not '" + a.preset + "'");
  }
  if (a.lattice != 0) {
    if (a.lattice < 3) throw starcal::app::CommandError("simulate: --lattice must be at least 3");
    if (a.lattice != cfg.lattice && (!cfg.outlier_frames.empty() || !cfg.missing_nodes.empty())) {
      throw starcal::app::CommandError("simulate: the faults preset is defined on its 10 x 10 lattice");
    }
    cfg.lattice = a.lattice;
  }
  if (a.frames != 0) {
    if (a.frames < 1) throw starcal::app::CommandError("simulate: --frames must be at least 1");
    cfg.frames = a.frames;
  }
  if (a.validation_points >= 0) cfg.validation_points = a.validation_points;
  if (a.preset != "orbit" && orbit_options_given(a)) {
    throw starcal::app::CommandError("simulate: --sky-frames, --holdout-frames, --focal-change-ppm and "
                                     "--magnitude-limit are for the orbit preset, not '" + a.preset + "'");
  }
  if (a.preset == "orbit") return run_orbit(a, cfg, sensor);
  if (sensor.thermal.enabled) return run_thermal(a, cfg, sensor);
  const SimulatedCampaign sim = simulate(sensor, cfg);
  const std::string comment = "starcal simulate --preset " + a.preset + " --seed " + std::to_string(a.seed);
  const std::string campaign = rows_to_csv(sim.campaign, comment + ": one row per frame");
  const std::string validation = rows_to_csv(sim.validation, comment + ": validation, one row per point (mean of " +
                                                                 std::to_string(cfg.frames) + " frames)");
  nlohmann::json truth_doc = truth_json(sim);
  std::string scan_csv;
  std::size_t scan_frames = 0;
  if (a.scan) scan_frames = simulate_scan_rows(a, sensor, cfg, comment, truth_doc, scan_csv);
  const std::string truth = truth_doc.dump(2) + "\n";
  const std::filesystem::path dir(a.out);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw starcal::app::CommandError(dir.string() + ": cannot create: " + ec.message());
  // The three files as one set: all of them or none.
  const FileRole outputs[] = {{dir / "campaign.csv", "campaign"}, {dir / "validation.csv", "validation set"},
                              {dir / "truth.json", "truth"}, {dir / "scan.csv", "scan"}};
  // The scan is part of the set only when asked for.
  StagedOutputs set({}, std::span<const FileRole>(outputs, a.scan ? 4 : 3));
  set.stage(outputs[0].path, std::string_view(campaign));
  set.stage(outputs[1].path, std::string_view(validation));
  set.stage(outputs[2].path, std::string_view(truth));
  if (a.scan) set.stage(outputs[3].path, std::string_view(scan_csv));
  set.commit();
  std::cout << "wrote " << (dir / "campaign.csv").string() << " (" << sim.campaign.size() << " frames), "
            << (dir / "validation.csv").string() << " (" << sim.validation.size() << " points), "
            << (dir / "truth.json").string();
  if (a.scan) std::cout << ", " << (dir / "scan.csv").string() << " (" << scan_frames << " frames)";
  std::cout << "\n";
}

}  // namespace

void starcal::app::add_simulate_command(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  auto* sub = app.add_subcommand("simulate", "Simulate a turntable calibration campaign, a validation set and the truth");
  sub->add_option("--out", args->out,
                  "output folder (campaign.csv, validation.csv, truth.json; thermal preset: campaign_m20c.csv, "
                  "campaign_p20c.csv, campaign_p60c.csv, ... instead of campaign.csv; orbit preset: also "
                  "observations.csv, observations_no_velocity.csv, holdout.csv)")
      ->required();
  sub->add_option("--preset", args->preset,
                  "sensor preset: paper, wide30, faults, misaligned, ideal, noise_only, physical, thermal, orbit")
      ->capture_default_str();
  sub->add_option("--seed", args->seed, "random seed (the output is deterministic given it)")
      ->check(starcal::app::unsigned_integer())
      ->capture_default_str();
  sub->add_option("--lattice", args->lattice, "nodes per axis (default: the preset's, 10 for paper)")
      ->check(starcal::app::integer_in(3, 128));
  sub->add_option("--frames", args->frames, "frames per node and per validation point (default 20)")
      ->check(starcal::app::integer_in(1, 10000));
  sub->add_option("--validation-points", args->validation_points, "validation points (default 200)")
      ->check(starcal::app::integer_in(0, 1000000));
  sub->add_flag("--scan", args->scan,
                "also write scan.csv: a sub-pixel turntable scan at the centre and four sites at 2/3 of the half field "
                "(for fit --scurve-scan); truth.json then holds the S-curve truth at each site");
  sub->add_option("--scan-steps", args->scan_steps, "scan positions per axis and site (steps of 1/12 px)")
      ->check(starcal::app::integer_in(2, 240))
      ->capture_default_str();
  sub->add_option("--scan-frames", args->scan_frames, "frames per scan position")
      ->check(starcal::app::integer_in(1, 10000))
      ->capture_default_str();
  const std::string range = "whole degrees C in [" + std::to_string(starcal::ground::kMinThermalTemperatureC) +
                            ", " + std::to_string(starcal::ground::kMaxThermalTemperatureC) + "], at least " +
                            std::to_string(starcal::ground::kMinPlateauSeparationC) + " C apart";
  sub->add_option("--temperatures", args->temperatures,
                  "thermal preset: plateau temperatures, one campaign_<m|p>NNc.csv each (default -20,20,60; " +
                      range + ")")
      ->delimiter(',')
      ->check(starcal::app::integer_in(starcal::ground::kMinThermalTemperatureC,
                                       starcal::ground::kMaxThermalTemperatureC));
  sub->add_option("--validation-temperatures", args->validation_temperatures,
                  "thermal preset: validation temperatures, --validation-points points each, all in validation.csv "
                  "(default 0,20,40; " + range + ")")
      ->delimiter(',')
      ->check(starcal::app::integer_in(starcal::ground::kMinThermalTemperatureC,
                                       starcal::ground::kMaxThermalTemperatureC));
  sub->add_option("--sky-frames", args->sky_frames,
                  "orbit preset: frames in observations.csv (default 200)")
      ->check(starcal::app::integer_in(1, starcal::ground::kMaxOrbitFrames));
  sub->add_option("--holdout-frames", args->holdout_frames,
                  "orbit preset: frames in holdout.csv, interleaved in time with the fit frames (default 100)")
      ->check(starcal::app::integer_in(0, starcal::ground::kMaxOrbitFrames));
  sub->add_option("--focal-change-ppm", args->focal_change_ppm,
                  "orbit preset: change of the focal length on orbit, ppm (default 250)")
      ->check(starcal::app::finite_in(-starcal::ground::kMaxFocalChangePpm, starcal::ground::kMaxFocalChangePpm));
  sub->add_option("--magnitude-limit", args->magnitude_limit,
                  "orbit preset: faintest visual magnitude measured (default 5.5; the star list ends at 6)")
      ->check(starcal::app::finite_in(-1.5, 6.0));
  sub->callback([args] { run(*args); });
}
