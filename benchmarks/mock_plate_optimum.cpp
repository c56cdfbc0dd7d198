// Finds the best 5-parameter SymmetricStroke for the cost of transport on the noise-free
// MockPlate, at the stroke's default amplitude and period, by Nelder-Mead from the square, sine
// and triangle presets. Writes the presets and the optimum to a CSV that docs/mock-plate.md
// quotes and tests/test_mock_plate.cpp checks.
//
//   mock_plate_optimum --out docs/figures/mock_plate_optimum.csv
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include "progress.hpp"
#include "wpg_tool.hpp"
#include <wpg/wpg.hpp>

namespace {

using Parameters = wpg::SymmetricStroke::Parameters;

constexpr int kSettlingPeriods = 15;  // steady state from rest: the rotation settles in ~5 s

struct Evaluation {
  double reward = 0.0;
  wpg::MockPlateTruth truth{};
};

/// Steady one-period reward of stroke w, from rest; strokes beyond the rig's limits score 0.
Evaluation evaluate(const wpg::SymmetricStroke& stroke, const Parameters& w) {
  try {
    const auto z = stroke.waveform(w);
    const auto truth = wpg::steady_state_truth(wpg::MockPlateParams{}.noise_free(), z, z.period(),
                                               kSettlingPeriods);
    return truth ? Evaluation{truth->reward, *truth} : Evaluation{};
  } catch (const wpg::InvalidArgument&) {
    return {};
  }
}

/// Nelder-Mead (standard coefficients 1, 2, 1/2, 1/2) maximising the reward, from a simplex of
/// x0 and x0 + step e_i. Stops when the rewards of the simplex agree to `tolerance`.
Parameters nelder_mead(const wpg::SymmetricStroke& stroke, const Parameters& x0, double step,
                       double tolerance, int& evaluations) {
  constexpr int n = wpg::SymmetricStroke::kParameters;
  std::array<Parameters, n + 1> x;
  std::array<double, n + 1> f{};
  const auto cost = [&](const Parameters& w) {
    ++evaluations;
    return -evaluate(stroke, w).reward;
  };
  x[0] = x0;
  for (int i = 0; i < n; ++i) {
    x[static_cast<std::size_t>(i + 1)] = x0;
    x[static_cast<std::size_t>(i + 1)](i) += step;
  }
  for (std::size_t i = 0; i <= n; ++i)
    f[i] = cost(x[i]);
  for (int iteration = 0; iteration < 2000; ++iteration) {
    std::array<std::size_t, n + 1> order{};
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return f[a] < f[b]; });
    const auto xs = x;
    const auto fs = f;
    for (std::size_t i = 0; i <= n; ++i) {
      x[i] = xs[order[i]];
      f[i] = fs[order[i]];
    }
    if (f[n] - f[0] < tolerance)
      break;
    Parameters centroid = Parameters::Zero();
    for (std::size_t i = 0; i < n; ++i)
      centroid += x[i] / n;
    const Parameters reflected = centroid + (centroid - x[n]);
    const double f_reflected = cost(reflected);
    if (f_reflected < f[0]) {
      const Parameters expanded = centroid + 2.0 * (centroid - x[n]);
      const double f_expanded = cost(expanded);
      x[n] = f_expanded < f_reflected ? expanded : reflected;
      f[n] = std::min(f_expanded, f_reflected);
    } else if (f_reflected < f[n - 1]) {
      x[n] = reflected;
      f[n] = f_reflected;
    } else {
      const Parameters contracted = f_reflected < f[n]
                                        ? Parameters(centroid + 0.5 * (reflected - centroid))
                                        : Parameters(centroid + 0.5 * (x[n] - centroid));
      const double f_contracted = cost(contracted);
      if (f_contracted < std::min(f_reflected, f[n])) {
        x[n] = contracted;
        f[n] = f_contracted;
      } else {
        for (std::size_t i = 1; i <= n; ++i) {
          x[i] = x[0] + 0.5 * (x[i] - x[0]);
          f[i] = cost(x[i]);
        }
      }
    }
  }
  return x[static_cast<std::size_t>(std::min_element(f.begin(), f.end()) - f.begin())];
}

/// Spread of one-flap rewards of stroke w on the default (noisy) plate, in online operation: 2000
/// consecutive one-period trials after 10 settling periods.
void print_one_flap_statistics(const wpg::SymmetricStroke& stroke, const char* name,
                               const Parameters& w) {
  constexpr int kFlaps = 2000;
  wpg::MockPlate plate;
  std::vector<double> setpoints;
  const auto z = stroke.waveform(w);
  wpg::sample_trajectory(z, z.period(), plate.info(), setpoints);
  wpg::StrokeRecord record;
  std::vector<double> reward(kFlaps);
  if (!plate.run(setpoints, {.period_s = z.period(), .periods = 1, .settling_periods = 10}, record))
    throw std::runtime_error("settling run faulted");
  for (double& r : reward) {
    if (!plate.run(setpoints, {.period_s = z.period(), .periods = 1, .settling_periods = 0},
                   record))
      throw std::runtime_error("run faulted");
    r = plate.truth().reward;
  }
  const double mean = std::accumulate(reward.begin(), reward.end(), 0.0) / kFlaps;
  double var = 0.0;
  double lag1 = 0.0;
  for (int i = 0; i < kFlaps; ++i) {
    const auto k = static_cast<std::size_t>(i);
    var += (reward[k] - mean) * (reward[k] - mean);
    if (i > 0)
      lag1 += (reward[k] - mean) * (reward[k - 1] - mean);
  }
  std::printf("one-flap rewards, %-8s: mean %.4f  sd %.4f  CV %.4f  lag-1 autocorrelation %.3f\n",
              name, mean, std::sqrt(var / (kFlaps - 1)), std::sqrt(var / (kFlaps - 1)) / mean,
              lag1 / var);
}

}  // namespace

int main(int argc, char** argv) {
  wpg_tool::App app{"Nelder-Mead search for the MockPlate's most efficient SymmetricStroke"};
  app.describe("mock_plate_optimum",
               {"mock_plate_optimum --out docs/figures/mock_plate_optimum.csv"});
  std::string out = "docs/figures/mock_plate_optimum.csv";
  app.add_option("--out", out, "CSV to write")->check(wpg_tool::path())->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const wpg_tool::Exit& e) {
    return e.code;
  }

  const wpg::SymmetricStroke stroke;
  std::ofstream csv(out);
  if (!csv) {
    std::fprintf(stderr, "mock_plate_optimum: cannot open %s for writing\n", out.c_str());
    return 1;
  }
  csv.precision(6);
  csv << "name,w1,w2,w3,w4,w5,reward,energy_j,angular_speed_rad_s,max_tracking_error_m\n";
  const auto write = [&](const char* name, Parameters w) {
    w /= w.cwiseAbs().maxCoeff();  // the waveform ignores the scale of w (SymmetricStroke)
    const Evaluation e = evaluate(stroke, w);
    csv << name;
    for (int i = 0; i < w.size(); ++i)
      csv << ',' << w(i);
    csv << ',' << e.reward << ',' << e.truth.energy_j << ',' << e.truth.mean_angular_speed_rad_s
        << ',' << e.truth.max_tracking_error_m << '\n';
    std::printf("%-18s w = [%.4f %.4f %.4f %.4f %.4f]  reward %.5f  E %.4f J  Omega %.4f rad/s\n",
                name, w(0), w(1), w(2), w(3), w(4), e.reward, e.truth.energy_j,
                e.truth.mean_angular_speed_rad_s);
  };
  const std::array<std::pair<const char*, Parameters>, 3> presets = {
      {{"square", wpg::SymmetricStroke::square()},
       {"sine", wpg::SymmetricStroke::sine()},
       {"triangle", wpg::SymmetricStroke::triangle()}}};
  for (const auto& [name, w] : presets)
    write(name, w);
  Parameters best = presets[0].second;
  double best_reward = -1.0;
  Progress progress("mock_plate_optimum: Nelder-Mead searches", presets.size());
  for (const auto& [name, w] : presets) {
    int evaluations = 0;
    const Parameters found = nelder_mead(stroke, w / w.maxCoeff(), 0.15, 1e-10, evaluations);
    const double reward = evaluate(stroke, found).reward;
    progress.advance();
    std::printf("Nelder-Mead from %-8s: reward %.6f after %d evaluations\n", name, reward,
                evaluations);
    if (reward > best_reward) {
      best_reward = reward;
      best = found;
    }
  }
  write("optimum", best);
  csv.close();
  if (!csv) {
    std::fprintf(stderr, "mock_plate_optimum: cannot write %s\n", out.c_str());
    return 1;
  }
  std::printf("wrote %s\n", out.c_str());
  for (const auto& [name, w] : presets)
    print_one_flap_statistics(stroke, name, w);
  print_one_flap_statistics(stroke, "optimum", best);
  return 0;
}
