// Writes the MockPlate analogues of the paper's Fig. 2 (spin-down in water against air) and
// Fig. 8 (forward speed against flapping frequency for sine strokes) as CSV, and prints the
// numbers quoted in docs/mock-plate.md. Plot with benchmarks/plot_mock_plate.py.
//
//   mock_plate_figures --out docs/figures
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "wpg_tool.hpp"
#include <wpg/wpg.hpp>

namespace {

constexpr double kSpinStart_rad_s = 3.0;
constexpr double kSpinDuration_s = 20.0;
constexpr int kSpeedWindow = 50;  // samples per encoder speed estimate (50 ms)

/// Spins the still plate to kSpinStart_rad_s in `medium` and records the encoder for
/// kSpinDuration_s; returns the angular speed from encoder differences over kSpeedWindow samples.
std::vector<double> spin_down(wpg::Medium medium, double& dt_s) {
  wpg::MockPlateParams params;
  params.medium = medium;
  wpg::MockPlate plate(params);
  const std::vector<double> still(plate.info().samples_per_period(1.0), 0.0);
  wpg::StrokeRecord record;
  plate.spin(kSpinStart_rad_s);
  const auto periods = static_cast<int>(kSpinDuration_s);
  if (!plate.run(still, {.period_s = 1.0, .periods = periods, .settling_periods = 0}, record))
    throw std::runtime_error("spin-down run faulted");
  std::vector<double> speed;
  for (wpg::Index i = 0; i + kSpeedWindow < record.size(); i += kSpeedWindow)
    speed.push_back((record.x_rad(i + kSpeedWindow) - record.x_rad(i)) * record.sample_rate_hz /
                    kSpeedWindow);
  dt_s = kSpeedWindow / record.sample_rate_hz;
  return speed;
}

}  // namespace

int main(int argc, char** argv) {
  wpg_tool::App app{"Write the MockPlate analogues of paper Figs. 2 and 8 as CSV"};
  app.describe("mock_plate_figures", {"mock_plate_figures --out docs/figures"});
  std::string out = "docs/figures";
  app.add_option("--out", out, "output directory")->check(wpg_tool::path())->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const wpg_tool::Exit& e) {
    return e.code;
  }

  // Fig. 2: spin-down, no heaving.
  double dt = 0.0;
  const std::vector<double> water = spin_down(wpg::Medium::water, dt);
  const std::vector<double> air = spin_down(wpg::Medium::air, dt);
  {
    std::ofstream csv(out + "/mock_plate_spin_down.csv");
    csv << "time_s,water_rad_s,air_rad_s\n";
    for (std::size_t i = 0; i < water.size(); ++i)
      csv << (static_cast<double>(i) + 0.5) * dt << ',' << water[i] << ',' << air[i] << '\n';
    if (!csv.flush()) {
      std::fprintf(stderr, "mock_plate_figures: cannot write %s/mock_plate_spin_down.csv\n",
                   out.c_str());
      return 1;
    }
  }

  // Fig. 8: steady forward speed of sine strokes of the default amplitude.
  const wpg::SymmetricStroke stroke_shape;
  const double amplitude = stroke_shape.params().amplitude_m;
  std::ofstream csv(out + "/mock_plate_speed_frequency.csv");
  csv << "frequency_hz,period_s,angular_speed_rad_s,forward_speed_m_s,forward_speed_sd_m_s\n";
  std::printf("Fig. 8: sine strokes, amplitude %.3f m\n frequency_hz  forward_speed_m_s\n",
              amplitude);
  wpg::MockPlate plate;
  wpg::StrokeRecord record;
  std::vector<double> setpoints;
  const double fs = plate.info().sample_rate_hz;
  for (int samples :
       {10000, 8000, 6000, 5000, 4000, 3000, 2500, 2000, 1600, 1250, 1000, 800, 700, 600, 500}) {
    const double period = samples / fs;
    const auto sine = [&](double t) {
      return amplitude * std::sin(2.0 * std::numbers::pi * t / period);
    };
    wpg::sample_trajectory(sine, period, plate.info(), setpoints);
    // Settle for 30 s, then record 20 s in one-period pieces.
    const int settle = static_cast<int>(std::ceil(30.0 / period));
    const int pieces = static_cast<int>(std::ceil(20.0 / period));
    if (!plate.run(setpoints, {.period_s = period, .periods = 1, .settling_periods = settle},
                   record))
      throw std::runtime_error("settling run faulted");
    double sum = 0.0;
    double sum_sq = 0.0;
    for (int k = 0; k < pieces; ++k) {
      if (!plate.run(setpoints, {.period_s = period, .periods = 1, .settling_periods = 0}, record))
        throw std::runtime_error("run faulted");
      const double speed = plate.truth().mean_angular_speed_rad_s;
      sum += speed;
      sum_sq += speed * speed;
    }
    const double mean = sum / pieces;
    const double sd = std::sqrt(std::max(0.0, sum_sq / pieces - mean * mean));
    const double lever = plate.info().lever_radius_m;
    csv << 1.0 / period << ',' << period << ',' << mean << ',' << mean * lever << ',' << sd * lever
        << '\n';
    std::printf(" %12.4f  %17.4f\n", 1.0 / period, mean * lever);
  }
  if (!csv.flush()) {
    std::fprintf(stderr, "mock_plate_figures: cannot write %s/mock_plate_speed_frequency.csv\n",
                 out.c_str());
    return 1;
  }
  std::printf("wrote %s/mock_plate_spin_down.csv and %s/mock_plate_speed_frequency.csv\n",
              out.c_str(), out.c_str());
  return 0;
}
