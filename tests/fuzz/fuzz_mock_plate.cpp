// libFuzzer target for MockPlate's text state (MockPlate::load(), as a simulated run's
// checkpoint holds it). See fuzz_loader.hpp for the property.
#include <cstddef>
#include <cstdint>
#include <istream>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_loader.hpp"
#include <wpg/wpg.hpp>

namespace {

std::string save_plate(const wpg::MockPlate& plate) {
  std::ostringstream os;
  plate.save(os);
  return os.str();
}

void load_plate(wpg::MockPlate& plate, std::istream& is) {
  plate.load(is);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  // A fresh plate, and the plate after one and after three flaps of the smoothed square.
  wpg::MockPlate plate({.seed = 9});
  std::vector<std::string> seeds{save_plate(plate)};
  const auto stroke = wpg::SymmetricStroke().waveform(wpg::SymmetricStroke::square());
  std::vector<double> setpoints;
  wpg::sample_trajectory(stroke, stroke.period(), plate.info(), setpoints);
  wpg::StrokeRecord record;
  for (int periods : {1, 2}) {
    (void)plate.run(setpoints, {.period_s = stroke.period(), .periods = periods}, record);
    seeds.push_back(save_plate(plate));
  }
  fuzz_loader::write_seeds(*argc, *argv, seeds);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static wpg::MockPlate plate;
  fuzz_loader::check_round_trip(plate, std::string_view(reinterpret_cast<const char*>(data), size),
                                load_plate, save_plate);
  return 0;
}
