// mock_plate_serve: one MockPlate behind stdin/stdout, for optimisers outside wpg (the CMA-ES
// comparison, benchmarks/cmaes_compare.py): each line "W1 W2 W3 W4 W5" plays that stroke as one
// one-flap online trial on the same plate, in sequence as wpg-learn does, and answers
// "MEASURED TRUE": the measured reward (inverse cost of transport, "nan" for a stroke outside
// the Learner's default safety envelope, which is not played) and the noise-free steady-state
// reward of the stroke. A line "t W1 W2 W3 W4 W5" answers the true reward only, playing nothing
// (for the optimiser's recommended policy).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "wpg_tool.hpp"
#include <wpg/wpg.hpp>

int main(int argc, char** argv) {
  wpg_tool::App app{"mock_plate_serve: one MockPlate answering one-flap trials on stdin/stdout"};
  app.describe("mock_plate_serve", {"mock_plate_serve --seed 3 < strokes.txt"});
  std::uint64_t seed = 1;
  double noise_scale = 1.0;
  app.add_option("--seed", seed, "the plate's seed, as wpg-learn --seed N seeds it")
      ->check(wpg_tool::whole<std::uint64_t>(0))
      ->capture_default_str();
  app.add_option("--mock-noise-scale", noise_scale, "as wpg-learn --mock-noise-scale")
      ->check(wpg_tool::non_negative())
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const wpg_tool::Exit& e) {
    return e.code;
  }
  const wpg::MockPlateParams params{.seed = seed, .noise_scale = noise_scale};
  wpg::MockPlate plate(params);
  const wpg::SymmetricStroke stroke({.amplitude_m = 0.03, .period_s = 1.0});
  const wpg::SafetyEnvelope envelope(wpg::default_envelope(plate.info().limits));
  wpg::CostOfTransport reward = wpg::CostOfTransport::of_rig(plate.info());
  std::vector<double> setpoints;
  wpg::StrokeRecord record;
  wpg::RewardResult score;
  std::string line;
  while (std::getline(std::cin, line)) {
    std::istringstream in(line);
    const bool truth_only = line.rfind("t ", 0) == 0;
    if (truth_only)
      in.ignore(2);
    wpg::SymmetricStroke::Parameters w;
    for (int i = 0; i < 5; ++i)
      in >> w(i);
    if (!in || !w.allFinite() || w.norm() == 0.0) {
      std::fprintf(stderr, "mock_plate_serve: expected five numbers, not all zero: '%s'\n",
                   line.c_str());
      return 2;
    }
    const auto waveform = stroke.waveform(w);
    const auto truth = wpg::steady_state_truth(params.noise_free(), waveform, waveform.period());
    const double true_reward = truth ? truth->reward : std::nan("");
    double measured = std::nan("");
    if (!truth_only && !envelope.check(waveform)) {
      wpg::sample_trajectory(waveform, waveform.period(), plate.info(), setpoints);
      if (plate.run(setpoints, {.period_s = waveform.period(), .periods = 1}, record)) {
        score.clear();
        reward.score(record, score);
        measured = score.value;
      }
    }
    if (truth_only)
      std::printf("%.17g\n", true_reward);
    else
      std::printf("%.17g %.17g\n", measured, true_reward);
    std::fflush(stdout);
  }
  return 0;
}
