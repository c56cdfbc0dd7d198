// libFuzzer target for the generator's text state (operator>> of wpg::Rng, as the checkpoint
// and MockPlate's state hold it). See fuzz_loader.hpp for the property.
#include <cstddef>
#include <cstdint>
#include <istream>
#include <sstream>
#include <string>
#include <string_view>

#include "fuzz_loader.hpp"
#include <wpg/core/random.hpp>

namespace {

std::string save_generator(const wpg::Rng& rng) {
  std::ostringstream os;
  os << rng;
  return os.str();
}

void load_generator(wpg::Rng& rng, std::istream& is) {
  if (!(is >> rng))
    throw wpg::FormatError("corrupt generator state");
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  wpg::Rng rng(42);
  const std::string fresh = save_generator(rng);
  rng.jump();
  (void)rng();
  fuzz_loader::write_seeds(*argc, *argv, {fresh, save_generator(rng)});
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static wpg::Rng rng;
  fuzz_loader::check_round_trip(rng, std::string_view(reinterpret_cast<const char*>(data), size),
                                load_generator, save_generator);
  return 0;
}
