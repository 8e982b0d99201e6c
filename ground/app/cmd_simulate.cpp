// starcal simulate: a simulated turntable campaign, a validation set and the
// truth for one of the sensor presets (ground/sim/include/starcal/ground/sim/simulator.hpp).
#include <filesystem>
#include <iostream>
#include <string>

#include "command.hpp"
#include "starcal/ground/io/atomic_file.hpp"
#include "starcal/ground/sim/simulator.hpp"

namespace {

struct SimulateArgs {
  std::string out;
  std::string preset = "paper";
  std::uint64_t seed = 1;
  int lattice = 0;
  int frames = 0;
  int validation_points = -1;
};

void run(const SimulateArgs& a) {
  using namespace starcal::ground;
  SimulationConfig cfg = preset_config(a.preset);
  const SensorModel sensor = preset_sensor(a.preset);
  cfg.seed = a.seed;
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
  const SimulatedCampaign sim = simulate(sensor, cfg);
  const std::string comment = "starcal simulate --preset " + a.preset + " --seed " + std::to_string(a.seed);
  const std::string campaign = rows_to_csv(sim.campaign, comment + ": one row per frame");
  const std::string validation = rows_to_csv(sim.validation, comment + ": validation, one row per point (mean of " +
                                                                 std::to_string(cfg.frames) + " frames)");
  const std::string truth = truth_json(sim).dump(2) + "\n";
  const std::filesystem::path dir(a.out);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw starcal::app::CommandError(dir.string() + ": cannot create: " + ec.message());
  write_file_atomically(dir / "campaign.csv", campaign);
  write_file_atomically(dir / "validation.csv", validation);
  write_file_atomically(dir / "truth.json", truth);
  std::cout << "wrote " << (dir / "campaign.csv").string() << " (" << sim.campaign.size() << " frames), "
            << (dir / "validation.csv").string() << " (" << sim.validation.size() << " points), "
            << (dir / "truth.json").string() << "\n";
}

starcal::app::Registration reg{[](CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  auto* sub = app.add_subcommand("simulate", "Simulate a turntable calibration campaign, a validation set and the truth");
  sub->add_option("--out", args->out, "output folder (campaign.csv, validation.csv, truth.json)")->required();
  sub->add_option("--preset", args->preset, "sensor preset: paper, wide30, faults, misaligned, ideal, noise_only")
      ->capture_default_str();
  sub->add_option("--seed", args->seed, "random seed (the output is deterministic given it)")->capture_default_str();
  sub->add_option("--lattice", args->lattice, "nodes per axis (default: the preset's, 10 for paper)");
  sub->add_option("--frames", args->frames, "frames per node and per validation point (default 20)");
  sub->add_option("--validation-points", args->validation_points, "validation points (default 200)");
  sub->callback([args] { run(*args); });
}};

}  // namespace
