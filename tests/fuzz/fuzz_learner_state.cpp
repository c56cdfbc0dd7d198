// libFuzzer target for the checkpoint's body: Learner::restore() of a learner of the stroke on
// MockPlate, which reads the trial count, the fault streak, the generator, the optimiser's state
// and the plate's (the format line and whatever wraps it are Checkpoint's). See fuzz_loader.hpp
// for the property.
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

using StrokeLearner = wpg::Learner<wpg::MockPlate>;

/// One learner over one plate, as wpg-learn builds them.
struct Run {
  wpg::MockPlate plate{{.seed = 5}};
  StrokeLearner learner{plate,
                        wpg::SymmetricStroke(),
                        wpg::StrokeLearningParams{}.shell_optimizer(wpg::SymmetricStroke::square()),
                        {.trials = 4, .seed = 6, .config = "fuzz_learner_state"}};
};

std::string save_learner(const StrokeLearner& learner) {
  std::ostringstream os;
  learner.save(os);
  return os.str();
}

void load_learner(StrokeLearner& learner, std::istream& is) {
  learner.restore(is);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  // The state before the first trial and after each of four.
  Run run;
  std::vector<std::string> seeds{save_learner(run.learner)};
  (void)run.learner.run([&](const wpg::TrialResult&) {
    seeds.push_back(save_learner(run.learner));
    return true;
  });
  fuzz_loader::write_seeds(*argc, *argv, seeds);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Run run;
  fuzz_loader::check_round_trip(run.learner,
                                std::string_view(reinterpret_cast<const char*>(data), size),
                                load_learner, save_learner);
  return 0;
}
