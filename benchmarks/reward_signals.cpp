// Writes the signals behind one reward as CSV, for docs/figures/reward_signals.png
// (benchmarks/plot_reward.py): a one-flap trial z = A sin(2 pi t / T), F = c ż + F0 measured
// with the sensors of tests/test_cost_of_transport.cpp (10 um encoder, 0.05 N load-cell noise),
// and what CostOfTransport's steps make of it: ż by a raw three-point derivative against the
// derivative of the low-passed z, and the filtered, tared force. Also the forward-backward
// filter's measured amplitude response against the Butterworth formula.
//
//   reward_signals --out docs/figures
#include <cmath>
#include <fstream>
#include <iostream>
#include <numbers>
#include <string>

#include "wpg_tool.hpp"
#include <wpg/core/random.hpp>
#include <wpg/reward/cost_of_transport.hpp>

namespace {

constexpr double kPi = std::numbers::pi;

/// Returns false if `path` could not be written.
bool write_signals(const std::string& path) {
  const double amplitude = 0.05;
  const double damping = 5.0;
  const double static_force = 5.0;
  const double w = 2.0 * kPi;
  const double z_quantum = 1e-5;
  const wpg::Index n = 1000;
  wpg::Rng rng(3);
  wpg::StrokeRecord r;
  r.resize(n);
  for (wpg::Index i = 0; i < n; ++i) {
    const double t = r.time(i);
    r.z_command_m(i) = amplitude * std::sin(w * t);
    r.z_measured_m(i) = z_quantum * std::round(r.z_command_m(i) / z_quantum);
    r.x_rad(i) = 1.5 * t;
    r.force_n(i) = damping * amplitude * w * std::cos(w * t) + static_force +
                   0.05 * wpg::detail::standard_normal_pair(rng)[0];
  }
  const auto time = [&](wpg::Index i) { return r.time(i); };
  Eigen::VectorXd raw_rate(n);
  wpg::differentiate(time, r.z_measured_m, raw_rate);
  wpg::ZeroPhaseLowPass filter;  // CostOfTransport's defaults
  Eigen::VectorXd z_filtered(n);
  Eigen::VectorXd force_filtered(n);
  filter.apply(r.z_measured_m, z_filtered);
  filter.apply(r.force_n, force_filtered);
  Eigen::VectorXd filtered_rate(n);
  wpg::differentiate(time, z_filtered, filtered_rate);
  wpg::CostOfTransport cot;
  const auto& b = cot.evaluate(r);

  std::ofstream os(path);
  os.precision(10);
  os << "time_s,zdot_true_m_s,zdot_raw_m_s,zdot_filtered_m_s,force_measured_n,"
        "force_filtered_tared_n,force_true_dynamic_n\n";
  for (wpg::Index i = 0; i < n; ++i) {
    const double t = r.time(i);
    os << t << ',' << amplitude * w * std::cos(w * t) << ',' << raw_rate(i) << ','
       << filtered_rate(i) << ',' << r.force_n(i) << ',' << force_filtered(i) - b.tare_force_n
       << ',' << damping * amplitude * w * std::cos(w * t) << '\n';
  }
  const double truth = damping * amplitude * amplitude * w * w / 2.0;
  std::cout << "one flap: E = " << b.energy_j << " J (closed form " << truth
            << " J), tare = " << b.tare_force_n << " N, reward = " << b.reward() << '\n';
  return static_cast<bool>(os.flush());
}

/// Returns false if `path` could not be written.
bool write_response(const std::string& path) {
  const double fs = 1000.0;
  const wpg::Index n = 4000;
  wpg::ZeroPhaseLowPass filter;
  const double fc = filter.params().cutoff_hz;
  const int order = filter.params().order;
  std::ofstream os(path);
  os.precision(12);
  os << "frequency_hz,measured_gain,formula_gain\n";
  Eigen::VectorXd x(n);
  Eigen::VectorXd y(n);
  for (int k = 1; k <= 80; ++k) {
    const double f = 0.5 * k;  // whole cycles over the central 2 s
    for (wpg::Index i = 0; i < n; ++i)
      x(i) = std::sin(2.0 * kPi * f * static_cast<double>(i) / fs);
    filter.apply(x, y);
    double s = 0.0;
    double c = 0.0;
    for (wpg::Index i = 1000; i < 3000; ++i) {
      const double phase = 2.0 * kPi * f * static_cast<double>(i) / fs;
      s += y(i) * std::sin(phase);
      c += y(i) * std::cos(phase);
    }
    const double measured = std::hypot(s, c) / 1000.0;
    const double ratio = std::tan(kPi * f / fs) / std::tan(kPi * fc / fs);
    os << f << ',' << measured << ',' << 1.0 / (1.0 + std::pow(ratio, 2 * order)) << '\n';
  }
  return static_cast<bool>(os.flush());
}

}  // namespace

int main(int argc, char** argv) {
  wpg_tool::App app{"Write the CSV behind docs/figures/reward_signals.png"};
  app.describe("reward_signals", {"reward_signals --out docs/figures"});
  std::string out = "docs/figures";
  app.add_option("--out", out, "output directory")->check(wpg_tool::path())->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const wpg_tool::Exit& e) {
    return e.code;
  }
  if (!write_signals(out + "/reward_signals.csv") ||
      !write_response(out + "/reward_filter_response.csv")) {
    std::cerr << "reward_signals: cannot write the CSV files into " << out << '\n';
    return 1;
  }
  return 0;
}
