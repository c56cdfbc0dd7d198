// Reads the strokes recorded by benchmarks/mock_plate_optimum in
// docs/figures/mock_plate_optimum.csv (the presets and the Nelder-Mead optimum on the noise-free
// MockPlate), which docs/mock-plate.md quotes and the tests measure against.
#pragma once

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include <wpg/wpg.hpp>

namespace wpg::testing {

struct RecordedRow {
  SymmetricStroke::Parameters w = SymmetricStroke::Parameters::Zero();
  double reward = 0.0;
};

/// The row `name` (square, sine, triangle or optimum); a test failure if it is missing.
inline RecordedRow recorded(const std::string& name) {
  const char* root = std::getenv("WPG_SOURCE_DIR");
  const std::string path =
      std::string(root != nullptr ? root : ".") + "/docs/figures/mock_plate_optimum.csv";
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot read " << path;
  std::string line;
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::string field;
    std::getline(row, field, ',');
    if (field != name)
      continue;
    RecordedRow out;
    for (int i = 0; i < 6; ++i) {
      std::getline(row, field, ',');
      (i < 5 ? out.w(i) : out.reward) = std::stod(field);
    }
    return out;
  }
  ADD_FAILURE() << "no row " << name << " in " << path;
  return {};
}

}  // namespace wpg::testing
