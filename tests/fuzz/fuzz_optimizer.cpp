// libFuzzer target for the optimiser's text state: WeightPerturbation::load() with its sampler's
// and baseline's state, in three configurations that cover every sampler and baseline state
// (the stroke's shell WP with a moving average; Gaussian WP of dynamic dimension with an
// evaluated baseline and box bounds; antithetic shell WP with a constant baseline). Every input
// goes to all three. See fuzz_loader.hpp for the property.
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

using StrokeWp = wpg::ShellWeightPerturbation<5>;
using BoxedWp = wpg::GaussianWeightPerturbation<wpg::Dynamic, wpg::EvaluatedBaseline>;
using MirrorWp =
    wpg::WeightPerturbation<wpg::Antithetic<wpg::ShellSampler<5>>, wpg::ConstantBaseline>;

StrokeWp stroke_wp() {
  return wpg::StrokeLearningParams{}.shell_optimizer(wpg::SymmetricStroke::square());
}
BoxedWp boxed_wp() {
  return BoxedWp(Eigen::Vector3d(0.5, -0.5, 1.0), wpg::GaussianSampler<>(3, 0.3),
                 {.learning_rate = 0.2,
                  .lower_bound = Eigen::Vector3d(-1.0, -2.0, 0.0),
                  .upper_bound = Eigen::Vector3d(1.0, 2.0, 3.0)});
}
MirrorWp mirror_wp() {
  return MirrorWp(wpg::SymmetricStroke::sine(),
                  wpg::Antithetic<wpg::ShellSampler<5>>(wpg::ShellSampler<5>(0.1)),
                  {.learning_rate = 0.5, .max_step_norm = 0.05}, wpg::ConstantBaseline(1.0));
}

template <class Optimizer>
std::string save_optimizer(const Optimizer& optimizer) {
  std::ostringstream os;
  optimizer.save(os);
  return os.str();
}

template <class Optimizer>
void load_optimizer(Optimizer& optimizer, std::istream& is) {
  optimizer.load(is);
}

/// The states of `optimizer` after 0..6 trials of a smooth objective, each with a pending ask.
template <class Optimizer>
void add_seeds(Optimizer optimizer, std::vector<std::string>& seeds) {
  wpg::Rng rng(3);
  seeds.push_back(save_optimizer(optimizer));
  for (int trial = 0; trial < 6; ++trial) {
    const auto& candidate = optimizer.ask(rng);
    seeds.push_back(save_optimizer(optimizer));
    optimizer.tell(candidate.squaredNorm() + candidate(0));
    seeds.push_back(save_optimizer(optimizer));
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  std::vector<std::string> seeds;
  add_seeds(stroke_wp(), seeds);
  add_seeds(boxed_wp(), seeds);
  add_seeds(mirror_wp(), seeds);
  fuzz_loader::write_seeds(*argc, *argv, seeds);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static StrokeWp stroke = stroke_wp();
  static BoxedWp boxed = boxed_wp();
  static MirrorWp mirror = mirror_wp();
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  fuzz_loader::check_round_trip(stroke, text, load_optimizer<StrokeWp>, save_optimizer<StrokeWp>);
  fuzz_loader::check_round_trip(boxed, text, load_optimizer<BoxedWp>, save_optimizer<BoxedWp>);
  fuzz_loader::check_round_trip(mirror, text, load_optimizer<MirrorWp>, save_optimizer<MirrorWp>);
  return 0;
}
