// The best reward each stroke parameterisation can reach on the noise-free MockPlate, at the
// default amplitude 3 cm and period 1 s (docs/learning.md, "Parameterisations, traces and
// starts"): Nelder-Mead on the steady-state reward from the square, the sine and the triangle of
// each policy, the best of the three kept. The spline's result is the reference of the others'
// percentages. Strokes the rig would refuse score 0, as in mock_plate_optimum.
//
//   stroke_optimum --out docs/figures/stroke_optimum.csv

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numeric>
#include <string>
#include <vector>

#include "progress.hpp"
#include "wpg_tool.hpp"
#include <wpg/wpg.hpp>

namespace {

constexpr int kSettlingPeriods = 15;  // steady state from rest, as mock_plate_optimum

/// Steady one-period reward of policy's stroke for w, from rest; 0 for a stroke the rig refuses.
template <class P>
double reward_of(const P& policy, const Eigen::VectorXd& w) {
  try {
    const auto z = policy.waveform(typename P::Parameters(w));
    const auto truth = wpg::steady_state_truth(wpg::MockPlateParams{}.noise_free(), z, z.period(),
                                               kSettlingPeriods);
    return truth ? truth->reward : 0.0;
  } catch (const wpg::InvalidArgument&) {
    return 0.0;
  }
}

/// Nelder-Mead (coefficients 1, 2, 1/2, 1/2) maximising f from the simplex x0, x0 + step e_i,
/// until the simplex's values agree to `tolerance` or 3000 iterations.
template <class F>
Eigen::VectorXd maximise(const F& f, const Eigen::VectorXd& x0, double step, double tolerance) {
  const auto n = static_cast<std::size_t>(x0.size());
  std::vector<Eigen::VectorXd> x(n + 1, x0);
  std::vector<double> v(n + 1);
  for (std::size_t i = 0; i <= n; ++i) {
    if (i > 0)
      x[i](static_cast<Eigen::Index>(i - 1)) += step;
    v[i] = -f(x[i]);
  }
  for (int iteration = 0; iteration < 3000; ++iteration) {
    std::vector<std::size_t> order(n + 1);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
    const auto xs = x;
    const auto vs = v;
    for (std::size_t i = 0; i <= n; ++i) {
      x[i] = xs[order[i]];
      v[i] = vs[order[i]];
    }
    if (v[n] - v[0] < tolerance)
      break;
    Eigen::VectorXd centroid = Eigen::VectorXd::Zero(x0.size());
    for (std::size_t i = 0; i < n; ++i)
      centroid += x[i] / static_cast<double>(n);
    const Eigen::VectorXd reflected = centroid + (centroid - x[n]);
    const double v_reflected = -f(reflected);
    if (v_reflected < v[0]) {
      const Eigen::VectorXd expanded = centroid + 2.0 * (centroid - x[n]);
      const double v_expanded = -f(expanded);
      x[n] = v_expanded < v_reflected ? expanded : reflected;
      v[n] = std::min(v_expanded, v_reflected);
    } else if (v_reflected < v[n - 1]) {
      x[n] = reflected;
      v[n] = v_reflected;
    } else {
      const Eigen::VectorXd contracted =
          v_reflected < v[n] ? Eigen::VectorXd(centroid + 0.5 * (reflected - centroid))
                             : Eigen::VectorXd(centroid + 0.5 * (x[n] - centroid));
      const double v_contracted = -f(contracted);
      if (v_contracted < std::min(v_reflected, v[n])) {
        x[n] = contracted;
        v[n] = v_contracted;
      } else {
        for (std::size_t i = 1; i <= n; ++i) {
          x[i] = x[0] + 0.5 * (x[i] - x[0]);
          v[i] = -f(x[i]);
        }
      }
    }
  }
  return x[static_cast<std::size_t>(std::min_element(v.begin(), v.end()) - v.begin())];
}

struct Result {
  std::string policy;
  Eigen::VectorXd w;
  double reward = 0.0;
};

/// The best of the searches from the policy's square, sine and triangle.
template <class P>
Result best_of(const std::string& name, const P& policy) {
  Result best{name, {}, -1.0};
  for (const Eigen::VectorXd& start :
       {Eigen::VectorXd(policy.square()), Eigen::VectorXd(policy.sine()),
        Eigen::VectorXd(policy.triangle())}) {
    const Eigen::VectorXd unit = start / start.cwiseAbs().maxCoeff();
    const auto f = [&](const Eigen::VectorXd& w) { return reward_of(policy, w); };
    const Eigen::VectorXd found = maximise(f, unit, 0.15, 1e-10);
    const double reward = f(found);
    if (reward > best.reward)
      best = {name, found / found.cwiseAbs().maxCoeff(), reward};
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  wpg_tool::App app{"Nelder-Mead search for the best stroke of each parameterisation on MockPlate"};
  app.describe("stroke_optimum", {"stroke_optimum --out docs/figures/stroke_optimum.csv"});
  std::string out = "docs/figures/stroke_optimum.csv";
  app.add_option("--out", out, "CSV to write")->check(wpg_tool::path())->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const wpg_tool::Exit& e) {
    return e.code;
  }
  std::ofstream csv(out);
  if (!csv) {
    std::fprintf(stderr, "stroke_optimum: cannot open %s for writing\n", out.c_str());
    return 1;
  }
  Progress progress("stroke_optimum: Nelder-Mead searches", 4);
  std::vector<Result> results;
  results.push_back(best_of("spline", wpg::SymmetricStroke()));
  progress.advance();
  results.push_back(best_of("base-waveforms", wpg::BaseWaveformStroke()));
  progress.advance();
  for (const int k : {3, 5}) {
    results.push_back(best_of("fourier:" + std::to_string(k), wpg::FourierStroke<>({}, k)));
    progress.advance();
  }
  csv.precision(6);
  csv << "policy,reward,percent_of_spline,w\n";
  for (const Result& r : results) {
    const double percent = 100.0 * r.reward / results.front().reward;
    csv << r.policy << ',' << r.reward << ',' << percent << ',';
    for (Eigen::Index i = 0; i < r.w.size(); ++i)
      csv << (i > 0 ? " " : "") << r.w(i);
    csv << '\n';
    std::printf("%-15s best reward %.5f (%.1f %% of the spline's)\n", r.policy.c_str(), r.reward,
                percent);
  }
  return 0;
}
