// learning_curves: the paper's learning results (Figs. 5, 6, 7) reproduced on MockPlate with the
// Learner and the StrokeLearningParams preset, written as CSV for benchmarks/plot_learning.py
// (docs/learning.md).
//
//   fig5: episodic steady-state trials, shell against Gaussian sampling at matched RMS magnitude;
//   fig6: online one-flap learning from the smoothed square;
//   fig7: the waveform at the start, midway and at the end of one fig6 run.
//
// Each run uses seed s for both the learner and the plate, as `wpg-learn --seed s`. Every
// `--truth-every` trials the current w is also scored on the noise-free plate
// (steady_state_truth), which is what the convergence thresholds refer to.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include "progress.hpp"
#include "wpg_tool.hpp"
#include <wpg/wpg.hpp>

namespace {

namespace fs = std::filesystem;
using Parameters = wpg::SymmetricStroke::Parameters;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Noise-free steady-state reward of the stroke w (15 settling periods from rest, 16th scored).
double true_reward(const Parameters& w) {
  const auto z = wpg::SymmetricStroke().waveform(w);
  const auto truth = wpg::steady_state_truth(wpg::MockPlateParams{}.noise_free(), z, z.period());
  return truth ? truth->reward : kNaN;
}

/// One learning run: the measured reward of every trial (NaN if not ok), the true reward of w
/// before trial 1 and after every `truth_every`-th trial, and w after every trial (w[0] = w0).
struct Run {
  std::vector<double> measured;
  std::vector<double> truth;  // truth[j] is after trial j * truth_every
  std::vector<Parameters> w;
};

template <class Optimizer>
Run learn(Optimizer optimizer, std::uint64_t seed, const wpg::LearnerParams& params,
          std::uint64_t truth_every) {
  wpg::MockPlate plate({.seed = seed});
  Run run;
  run.w.push_back(optimizer.parameters());
  run.truth.push_back(true_reward(optimizer.parameters()));
  wpg::LearnerParams seeded = params;
  seeded.seed = wpg::learner_seed(seed);  // as wpg-learn --seed: apart from the plate's words
  wpg::Learner learner(plate, wpg::SymmetricStroke(), std::move(optimizer), seeded);
  const auto summary = learner.run([&](const wpg::TrialResult& r) {
    run.measured.push_back(r.status == wpg::TrialStatus::ok ? r.reward : kNaN);
    run.w.push_back(r.w);
    if (r.trial % truth_every == 0)
      run.truth.push_back(true_reward(r.w));
    return true;
  });
  if (summary.reason != wpg::StopReason::completed)
    throw std::runtime_error("learning run with seed " + std::to_string(seed) +
                             " did not complete");
  return run;
}

struct MeanSd {
  double mean = kNaN, sd = kNaN;
  int n = 0;
};

/// Mean and sample standard deviation of the finite values.
MeanSd mean_sd(const std::vector<double>& values) {
  MeanSd m;
  double sum = 0.0;
  for (double v : values)
    if (std::isfinite(v)) {
      sum += v;
      ++m.n;
    }
  if (m.n == 0)
    return m;
  m.mean = sum / m.n;
  double ss = 0.0;
  for (double v : values)
    if (std::isfinite(v))
      ss += (v - m.mean) * (v - m.mean);
  m.sd = m.n > 1 ? std::sqrt(ss / (m.n - 1)) : 0.0;
  return m;
}

/// Column j of a set of runs' series.
template <class Get>
std::vector<double> column(const std::vector<Run>& runs, Get get) {
  std::vector<double> out;
  out.reserve(runs.size());
  for (const Run& r : runs)
    out.push_back(get(r));
  return out;
}

void write_number(std::ostream& os, double v) {
  if (std::isfinite(v))
    os << v;
  else
    os << "nan";
}

/// Rows `label,trial,measured_mean,measured_sd,true_mean,true_sd,runs`: the measured reward of each
/// trial across runs, and the true reward where it was evaluated (nan elsewhere). Trial 0 is w0.
void write_curves(std::ostream& os, const std::string& label, const std::vector<Run>& runs,
                  std::uint64_t truth_every) {
  const std::size_t trials = runs.front().measured.size();
  for (std::size_t t = 0; t <= trials; ++t) {
    const MeanSd m =
        t == 0 ? MeanSd{} : mean_sd(column(runs, [&](const Run& r) { return r.measured[t - 1]; }));
    const MeanSd g =
        t % truth_every == 0
            ? mean_sd(column(runs, [&](const Run& r) { return r.truth[t / truth_every]; }))
            : MeanSd{};
    os << label << ',' << t << ',';
    write_number(os, m.mean);
    os << ',';
    write_number(os, m.sd);
    os << ',';
    write_number(os, g.mean);
    os << ',';
    write_number(os, g.sd);
    os << ',' << runs.size() << '\n';
  }
}

/// First trial at which the true reward reaches `fraction` of the optimum (evaluated every
/// `truth_every` trials), or -1 if never.
long long trials_to(const Run& run, double fraction, double optimum, std::uint64_t truth_every) {
  for (std::size_t j = 0; j < run.truth.size(); ++j)
    if (run.truth[j] >= fraction * optimum)
      return static_cast<long long>(j * truth_every);
  return -1;
}

/// Rows `label,seed,trials_to_90,trials_to_95,final_true_reward,late_true_reward,final_angle_deg`
/// per run; `late_true_reward` is the mean true reward over the last quarter of the trials (w
/// keeps moving around the optimum, so one final snapshot is noisy).
void write_seed_summary(std::ostream& os, const std::string& label, const std::vector<Run>& runs,
                        double optimum, const Parameters& w_opt, std::uint64_t truth_every) {
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const Run& r = runs[i];
    const double cosine = std::min(1.0, r.w.back().normalized().dot(w_opt.normalized()));
    os << label << ',' << (i + 1) << ',' << trials_to(r, 0.90, optimum, truth_every) << ','
       << trials_to(r, 0.95, optimum, truth_every) << ',';
    write_number(os, r.truth.back());
    os << ',';
    const std::size_t late = r.truth.size() - (r.truth.size() - 1) / 4 - 1;
    write_number(
        os, mean_sd({r.truth.begin() + static_cast<std::ptrdiff_t>(late), r.truth.end()}).mean);
    os << ',' << std::acos(cosine) * 180.0 / std::numbers::pi << '\n';
  }
}

std::ofstream open_csv(const fs::path& path, const std::string& header) {
  std::ofstream os(path);
  if (!os)
    throw std::runtime_error("cannot write '" + path.string() + "'");
  os.precision(8);
  os << header << '\n';
  return os;
}

struct Options {
  std::string figure = "all";
  std::uint64_t seeds = 10;
  std::uint64_t trials_fig5 = 300;
  std::uint64_t trials_fig6 = 400;
  std::uint64_t truth_every = 5;
  int periods_per_trial = 3;
  int settling_periods = 12;
  std::string out = "docs/figures";
  /// The preset, whose radius and learning rate can be varied (the radius study of
  /// docs/learning.md).
  wpg::StrokeLearningParams preset{};
};

// The recorded optimum of docs/mock-plate.md (docs/figures/mock_plate_optimum.csv).
const Parameters kOptimumW = (Parameters() << 0.382657, 0.76018, 1, 0.732783, 0.37092).finished();
constexpr double kOptimumReward = 5.5843;

void fig5(const Options& o) {
  const auto w0 = wpg::SymmetricStroke::square();
  const wpg::StrokeLearningParams& preset = o.preset;
  const wpg::LearnerParams params{.trials = o.trials_fig5,
                                  .periods_per_trial = o.periods_per_trial,
                                  .settling_periods = o.settling_periods};
  std::vector<Run> shell, gaussian;
  Progress progress("learning_curves: Fig. 5 runs", 2 * o.seeds);
  for (std::uint64_t s = 1; s <= o.seeds; ++s) {
    shell.push_back(learn(preset.shell_optimizer(w0), s, params, o.truth_every));
    progress.advance();
    gaussian.push_back(learn(preset.gaussian_optimizer(w0), s, params, o.truth_every));
    progress.advance();
    std::fprintf(stderr, "fig5: seed %llu/%llu done\n", static_cast<unsigned long long>(s),
                 static_cast<unsigned long long>(o.seeds));
  }
  auto curves = open_csv(fs::path(o.out) / "learning_fig5.csv",
                         "sampler,trial,measured_mean,measured_sd,true_mean,true_sd,runs");
  curves << "# " << o.periods_per_trial << " recorded periods after " << o.settling_periods
         << " settling periods per trial; radius " << preset.radius_fraction << " |w|, eta "
         << preset.learning_rate << "\n";
  write_curves(curves, "shell", shell, o.truth_every);
  write_curves(curves, "gaussian", gaussian, o.truth_every);
  auto seeds = open_csv(
      fs::path(o.out) / "learning_fig5_seeds.csv",
      "sampler,seed,trials_to_90,trials_to_95,final_true_reward,late_true_reward,final_angle_deg");
  write_seed_summary(seeds, "shell", shell, kOptimumReward, kOptimumW, o.truth_every);
  write_seed_summary(seeds, "gaussian", gaussian, kOptimumReward, kOptimumW, o.truth_every);
}

/// Online one-flap runs from the square (fig6), and the waveforms of the first run (fig7).
void fig6_fig7(const Options& o, bool want6, bool want7) {
  const auto w0 = wpg::SymmetricStroke::square();
  const wpg::LearnerParams params{.trials = o.trials_fig6};
  std::vector<Run> runs;
  const std::uint64_t n = want6 ? o.seeds : 1;
  Progress progress("learning_curves: Fig. 6 runs", n);
  for (std::uint64_t s = 1; s <= n; ++s) {
    runs.push_back(learn(o.preset.shell_optimizer(w0), s, params, o.truth_every));
    progress.advance();
  }
  if (want6) {
    auto curves = open_csv(fs::path(o.out) / "learning_fig6.csv",
                           "mode,trial,measured_mean,measured_sd,true_mean,true_sd,runs");
    curves << "# one flap per trial, no settling; radius " << o.preset.radius_fraction
           << " |w|, eta " << o.preset.learning_rate << "\n";
    write_curves(curves, "online", runs, o.truth_every);
    auto seeds = open_csv(
        fs::path(o.out) / "learning_fig6_seeds.csv",
        "mode,seed,trials_to_90,trials_to_95,final_true_reward,late_true_reward,final_angle_deg");
    write_seed_summary(seeds, "online", runs, kOptimumReward, kOptimumW, o.truth_every);
  }
  if (want7) {
    // "Midway": the first evaluated trial whose true reward is halfway from the start's to the
    // end's, i.e. the middle of the learning rather than of the trial budget.
    const Run& r = runs.front();
    const double half = 0.5 * (r.truth.front() + r.truth.back());
    std::size_t mid = 0;
    while (mid + 1 < r.truth.size() && r.truth[mid] < half)
      ++mid;
    const std::uint64_t mid_trial = mid * o.truth_every;
    const std::uint64_t last = r.w.size() - 1;
    const wpg::SymmetricStroke stroke;
    const auto z0 = stroke.waveform(r.w.front());
    const auto zm = stroke.waveform(r.w[mid_trial]);
    const auto z1 = stroke.waveform(r.w.back());
    const auto zt = stroke.waveform(wpg::SymmetricStroke::triangle());
    const auto zo = stroke.waveform(kOptimumW);
    auto os = open_csv(fs::path(o.out) / "learning_fig7.csv",
                       "t_s,initial_m,intermediate_m,final_m,triangle_m,optimum_m");
    os << "# seed 1; initial = trial 0 (true reward " << r.truth.front()
       << "), intermediate = trial " << mid_trial << " (" << r.truth[mid] << "), final = trial "
       << last << " (" << r.truth.back() << ")\n";
    const int samples = 241;
    for (int i = 0; i < samples; ++i) {
      const double t = z0.period() * i / (samples - 1);
      os << t << ',' << z0(t) << ',' << zm(t) << ',' << z1(t) << ',' << zt(t) << ',' << zo(t)
         << '\n';
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  wpg_tool::App app{"Reproduce the paper's learning results (Figs. 5-7) on MockPlate as CSV"};
  app.describe("learning_curves", {"learning_curves --out docs/figures",
                                   "learning_curves --figure fig6 --seeds 4 --out out/learning"});
  app.add_option("--figure", o.figure, "fig5, fig6, fig7 or all")
      ->check(wpg_tool::one_of({"fig5", "fig6", "fig7", "all"}))
      ->capture_default_str();
  app.add_option("--seeds", o.seeds, "runs per curve (seeds 1..N)")
      ->check(wpg_tool::whole<std::uint64_t>(2, 1000))
      ->capture_default_str();
  app.add_option("--trials-fig5", o.trials_fig5, "episodic trials per Fig. 5 run")
      ->check(wpg_tool::whole<std::uint64_t>(1))
      ->capture_default_str();
  app.add_option("--trials-fig6", o.trials_fig6, "one-flap trials per Fig. 6/7 run")
      ->check(wpg_tool::whole<std::uint64_t>(1))
      ->capture_default_str();
  app.add_option("--truth-every", o.truth_every, "score w on the noise-free plate every N trials")
      ->check(wpg_tool::whole<std::uint64_t>(1))
      ->capture_default_str();
  app.add_option("--periods-per-trial", o.periods_per_trial, "Fig. 5: recorded periods per trial")
      ->check(wpg_tool::whole(1))
      ->capture_default_str();
  app.add_option("--settling-periods", o.settling_periods, "Fig. 5: settling periods per trial")
      ->check(wpg_tool::whole(0))
      ->capture_default_str();
  app.add_option("--radius", o.preset.radius_fraction, "shell radius as a fraction of |w|")
      ->check(wpg_tool::positive())
      ->capture_default_str();
  app.add_option("--learning-rate", o.preset.learning_rate, "eta")
      ->check(wpg_tool::positive())
      ->capture_default_str();
  app.add_option("--out", o.out, "directory for the CSV files")
      ->check(wpg_tool::path())
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const wpg_tool::Exit& e) {
    return e.code;
  }
  try {
    fs::create_directories(o.out);
    if (o.figure == "fig5" || o.figure == "all")
      fig5(o);
    if (o.figure != "fig5")
      fig6_fig7(o, o.figure == "fig6" || o.figure == "all",
                o.figure == "fig7" || o.figure == "all");
  } catch (const std::exception& e) {
    std::cerr << "learning_curves: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
