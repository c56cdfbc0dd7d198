// wpg-stroke-surrogate: learns the 5-parameter SymmetricStroke with shell weight perturbation
// on the analytic reward of paper eq. (17), r = <|V|> / <V^2> (heave speed V = z'), plus
// Gaussian measurement noise. At fixed amplitude and period <|V|> = 4A/T is fixed, so the
// triangle wave, with the least mean squared speed, is optimal (paper sec. 7).
//
// Writes a trial log (CSV, one row per trial, flushed as it goes) and the initial, middle and
// final waveforms (CSV) for plotting.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include <wpg/wpg.hpp>

namespace {

using Params = wpg::SymmetricStroke::Parameters;

// r / r_triangle, where r_triangle = 1 / (4A/T) is the ideal triangle's reward: 1 at the optimum.
double normalised_reward(const wpg::StrokeWaveform& z) {
  constexpr int kSamples = 480;
  double mean_abs = 0.0, mean_sq = 0.0;
  for (int i = 0; i < kSamples; ++i) {
    const double v = z.velocity(z.period() * (i + 0.5) / kSamples);
    mean_abs += std::abs(v);
    mean_sq += v * v;
  }
  mean_abs /= kSamples;
  mean_sq /= kSamples;
  const double nominal_speed = 4.0 * z.amplitude() / z.period();
  return mean_abs / mean_sq * nominal_speed;
}

void write_waveform(std::ostream& os, const std::string& label, const wpg::StrokeWaveform& z) {
  for (int i = 0; i <= 200; ++i) {
    const double t = z.period() * i / 200.0;
    os << label << ',' << t << ',' << z(t) << ',' << z.velocity(t) << '\n';
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Learn the heave stroke on the analytic reward <|V|>/<V^2> of paper eq. (17) with shell "
      "weight perturbation."};
  double radius = 0.04;
  double learning_rate = 16.0;
  double noise = 0.01;
  int trials = 400;
  std::uint64_t seed = 1;
  std::string out_dir = "out/demo";
  app.add_option("--radius", radius, "shell radius as a fraction of |w|")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--learning-rate", learning_rate, "eta")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--noise", noise, "sd of the additive measurement noise on the reward")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--trials", trials, "number of trials")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--seed", seed, "random seed")->capture_default_str();
  app.add_option("--out", out_dir, "directory for log.csv and waveforms.csv")
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  const wpg::SymmetricStroke stroke;
  const Params w0 = wpg::SymmetricStroke::square();
  const double norm = w0.norm();
  wpg::ShellWeightPerturbation<5> wp(
      w0, wpg::ShellSampler<5>(radius * norm),
      {.learning_rate = learning_rate, .goal = wpg::Goal::Maximize, .fixed_norm = norm});
  wpg::Rng rng(seed);
  wpg::Rng noise_rng(seed ^ 0x9e3779b97f4a7c15ULL);

  std::filesystem::create_directories(out_dir);
  std::ofstream log(out_dir + "/log.csv");
  std::ofstream waves(out_dir + "/waveforms.csv");
  if (!log || !waves) {
    std::cerr << "wpg-stroke-surrogate: cannot write into '" << out_dir << "'\n";
    return 1;
  }
  log << "trial,reward,true_reward,baseline,w1,w2,w3,w4,w5,z1,z2,z3,z4,z5\n";
  waves << "label,t,z,velocity\n";
  write_waveform(waves, "initial", stroke.waveform(wp.parameters()));
  for (int trial = 1; trial <= trials; ++trial) {
    const auto z = stroke.waveform(wp.ask(rng));
    const double measured =
        normalised_reward(z) + noise * wpg::detail::standard_normal_pair(noise_rng)[0];
    wp.tell(measured);
    log << trial << ',' << measured << ',' << normalised_reward(stroke.waveform(wp.parameters()))
        << ',' << wp.last_baseline();
    for (double w : wp.parameters())
      log << ',' << w;
    for (double dz : wp.perturbation())
      log << ',' << dz;
    log << '\n' << std::flush;
    if (trial == trials / 2)
      write_waveform(waves, "middle", stroke.waveform(wp.parameters()));
  }
  write_waveform(waves, "final", stroke.waveform(wp.parameters()));
  const double start = normalised_reward(stroke.waveform(w0));
  const double end = normalised_reward(stroke.waveform(wp.parameters()));
  std::printf("reward (1 = ideal triangle): %.4f -> %.4f after %d trials; log in %s/log.csv\n",
              start, end, trials, out_dir.c_str());
  return 0;
}
