// stroke_waveforms: the waveforms of wpg::SymmetricStroke as CSV, for the figures of
// docs/guide.md ("The stroke policy", paper Fig. 3) and the README (benchmarks/plot_learning.py).
//
//   stroke_waveforms --out docs/figures
//       stroke_knots.csv      the 13 knots (t = kT/12) of an example w and of the square, sine and
//                             triangle presets that `wpg-learn --init` offers: the knot value
//                             before scaling (0, w1..w5, 0, -w1..-w5, 0) and z at the knot [m]
//       stroke_waveforms.csv  z(t) [m] of the same four strokes over one period
//   stroke_waveforms --log LOG --trials 0,50,400 --csv FILE
//       z(t) [m] of the policy after each listed trial of a wpg-learn trial log (0: --init)
//
// Every number is written in shortest round-trip form. The strokes have wpg-learn's default
// amplitude (0.03 m) and period (1 s) unless --amplitude and --period say otherwise.
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include "wpg_tool.hpp"
#include <wpg/wpg.hpp>

namespace {

namespace fs = std::filesystem;
using Parameters = wpg::SymmetricStroke::Parameters;
constexpr int kSamples = 361;  // per period, both ends included

/// `v` in shortest round-trip form.
std::string text(double v) {
  char buffer[32];
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, end);
}

std::ofstream open_csv(const fs::path& path, const std::string& header) {
  if (path.has_parent_path())
    fs::create_directories(path.parent_path());
  std::ofstream os(path);
  if (!os)
    throw std::runtime_error("cannot write '" + path.string() + "'");
  os << header << '\n';
  return os;
}

using Strokes = std::vector<std::pair<std::string, Parameters>>;

/// Columns `t_s,<name>_m...`: z(t) of each stroke at kSamples times over one period.
void write_waveforms(const fs::path& path, const wpg::SymmetricStroke& stroke,
                     const Strokes& strokes) {
  std::string header = "t_s";
  std::vector<wpg::StrokeWaveform> z;
  for (const auto& [name, w] : strokes) {
    header += "," + name + "_m";
    z.push_back(stroke.waveform(w));
  }
  auto os = open_csv(path, header);
  const double period = stroke.params().period_s;
  for (int i = 0; i < kSamples; ++i) {
    const double t = period * i / (kSamples - 1);
    os << text(t);
    for (const auto& zi : z)
      os << ',' << text(zi(t));
    os << '\n';
  }
  if (!os)
    throw std::runtime_error("cannot write '" + path.string() + "'");
}

/// Rows `stroke,knot,t_s,knot_value,z_m` for knots 1..13 (the paper's counting) of each stroke.
void write_knots(const fs::path& path, const wpg::SymmetricStroke& stroke, const Strokes& strokes) {
  auto os = open_csv(path, "stroke,knot,t_s,knot_value,z_m");
  const int knots = wpg::SymmetricStroke::kKnots;
  for (const auto& [name, w] : strokes) {
    const auto y = wpg::SymmetricStroke::knot_values(w);
    const auto z = stroke.waveform(w);
    for (int k = 0; k <= knots; ++k) {
      const double t = z.period() * k / knots;
      os << name << ',' << (k + 1) << ',' << text(t) << ',' << text(y(k % knots)) << ','
         << text(z(t)) << '\n';
    }
  }
  if (!os)
    throw std::runtime_error("cannot write '" + path.string() + "'");
}

Parameters preset(const std::string& name) {
  if (name == "square")
    return wpg::SymmetricStroke::square();
  if (name == "sine")
    return wpg::SymmetricStroke::sine();
  return wpg::SymmetricStroke::triangle();
}

}  // namespace

int main(int argc, char** argv) {
  wpg_tool::App app{"Write the waveforms of wpg::SymmetricStroke as CSV (docs/guide.md, README)"};
  app.describe("stroke_waveforms",
               {"stroke_waveforms --out docs/figures",
                "stroke_waveforms --log out/demo/log.csv --trials 0,25,400 --csv strokes.csv"});
  std::string out;
  std::vector<double> example{0.45, 0.9, 1.0, 0.7, 0.25};
  std::string log, csv, init = "square";
  std::vector<std::uint64_t> trials;
  wpg::SymmetricStrokeParams params;
  app.add_option("--out", out, "write stroke_knots.csv and stroke_waveforms.csv into DIR")
      ->check(wpg_tool::path());
  app.add_option("--example", example, "w1..w5 of the example stroke in stroke_knots.csv")
      ->expected(5)
      ->check(wpg_tool::finite())
      ->capture_default_str();
  app.add_option("--log", log, "a wpg-learn trial log")->check(wpg_tool::path());
  app.add_option("--trials", trials, "with --log: the trials after which to draw the policy")
      ->delimiter(',')
      ->check(wpg_tool::whole<std::uint64_t>(0));
  app.add_option("--init", init, "with --log: the stroke of trial 0 (wpg-learn's --init)")
      ->check(wpg_tool::one_of({"square", "sine", "triangle"}))
      ->capture_default_str();
  app.add_option("--csv", csv, "with --log: the CSV file to write")->check(wpg_tool::path());
  app.add_option("--amplitude", params.amplitude_m, "peak heave A [m]")
      ->check(wpg_tool::positive())
      ->capture_default_str();
  app.add_option("--period", params.period_s, "flap period T [s]")
      ->check(wpg_tool::positive())
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const wpg_tool::Exit& e) {
    return e.code;
  }
  if (out.empty() == log.empty() || log.empty() != csv.empty() || log.empty() != trials.empty()) {
    std::cerr << "stroke_waveforms: give either --out DIR or --log LOG --trials LIST --csv FILE\n";
    return 2;
  }
  try {
    const wpg::SymmetricStroke stroke(params);
    if (!out.empty()) {
      Strokes strokes{{"example", Eigen::Map<const Parameters>(example.data())}};
      for (const char* name : {"square", "sine", "triangle"})
        strokes.emplace_back(name, preset(name));
      write_knots(fs::path(out) / "stroke_knots.csv", stroke, strokes);
      write_waveforms(fs::path(out) / "stroke_waveforms.csv", stroke, strokes);
      return 0;
    }
    const std::vector<wpg::TrialLog::Row> rows = wpg::TrialLog::read(log);
    Strokes strokes;
    for (std::uint64_t trial : trials) {
      if (trial > rows.size())
        throw std::runtime_error("--trials: the log has " + std::to_string(rows.size()) +
                                 " trials, not " + std::to_string(trial));
      if (trial > 0 && rows[trial - 1].trial != trial)
        throw std::runtime_error("--trials: row " + std::to_string(trial) +
                                 " of the log is trial " + std::to_string(rows[trial - 1].trial));
      if (trial > 0 && rows[trial - 1].w.size() != Parameters::SizeAtCompileTime)
        throw std::runtime_error("--log: not the log of a five-parameter SymmetricStroke");
      strokes.emplace_back("trial_" + std::to_string(trial),
                           trial == 0 ? preset(init) : Parameters(rows[trial - 1].w));
    }
    write_waveforms(csv, stroke, strokes);
  } catch (const std::exception& e) {
    std::cerr << "stroke_waveforms: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
