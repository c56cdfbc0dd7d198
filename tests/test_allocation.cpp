// Shows that the learning loop's building blocks allocate nothing once constructed when the
// dimension is fixed. Two guards: a replaced global operator new counts every C++ allocation, and
// Eigen's own runtime check (EIGEN_RUNTIME_NO_MALLOC, defined for wpg_tests by tests/CMakeLists.txt)
// aborts on any Eigen heap allocation, which goes through malloc rather than operator new.
#ifndef EIGEN_RUNTIME_NO_MALLOC
#error "compile with EIGEN_RUNTIME_NO_MALLOC (tests/CMakeLists.txt defines it for wpg_tests)"
#endif
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "analytic_rig.hpp"
#include "support/allocation_counter.hpp"
#include <wpg/wpg.hpp>

namespace {

// Runs `body` with Eigen allocations forbidden and returns how many operator-new allocations it
// made.
template <class F>
long allocations_in(F&& body) {
  const long before = wpg::testing::allocation_count();
  Eigen::internal::set_is_malloc_allowed(false);
  body();
  Eigen::internal::set_is_malloc_allowed(true);
  return wpg::testing::allocation_count() - before;
}

void keep(const void* p) {
  asm volatile("" : : "g"(p) : "memory");
}

TEST(Allocation, GuardsSeeAllocations) {
  EXPECT_GE(allocations_in([] {
              std::vector<int> v(100);
              keep(v.data());
            }),
            1);
#ifdef NDEBUG
  GTEST_SKIP() << "Eigen's malloc guard is an assert; build without NDEBUG (the dev preset)";
#endif
  EXPECT_DEATH(allocations_in([] {
                 Eigen::VectorXd v(100);
                 keep(v.data());
               }),
               "heap allocation is forbidden");
}

template <class Sampler, class Baseline>
void expect_allocation_free_loop(Sampler sampler) {
  using V = wpg::Vector<5>;
  wpg::WeightPerturbation<Sampler, Baseline> wp(V::Constant(1.0), sampler,
                                                {.learning_rate = 0.1, .fixed_norm = 2.0});
  wpg::Rng rng(1);
  const wpg::SymmetricStroke stroke;
  double sink = 0.0;
  const long count = allocations_in([&] {
    for (int i = 0; i < 1000; ++i) {
      const auto& candidate = wp.ask(rng);
      const auto z = stroke.waveform(candidate);
      const double value = z(0.1) + z.velocity(0.3) + candidate.squaredNorm();
      wp.tell(value);
      sink += value;
    }
  });
  EXPECT_EQ(count, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(Allocation, AskTellLoopWithFixedDimensionAllocatesNothing) {
  expect_allocation_free_loop<wpg::ShellSampler<5>, wpg::MovingAverageBaseline>(
      wpg::ShellSampler<5>(0.1));
  expect_allocation_free_loop<wpg::GaussianSampler<5>, wpg::EvaluatedBaseline>(
      wpg::GaussianSampler<5>(0.05));
  expect_allocation_free_loop<wpg::Antithetic<wpg::ShellSampler<5>>, wpg::NoBaseline>(
      wpg::Antithetic(wpg::ShellSampler<5>(0.1)));
}

TEST(Allocation, DynamicDimensionAllocatesOnlyAtConstruction) {
  wpg::ShellWeightPerturbation<> wp(Eigen::VectorXd::Ones(7), wpg::ShellSampler<>(7, 0.1));
  wpg::Rng rng(2);
  const long count = allocations_in([&] {
    for (int i = 0; i < 1000; ++i)
      wp.tell(wp.ask(rng).sum());
  });
  EXPECT_EQ(count, 0);
}

// The whole trial loop, with the CSV log and the checkpoint written after every trial: once the
// first trials have sized its buffers, a trial allocates nothing.
TEST(Allocation, LearnerTrialLoopAllocatesNothingOnceWarm) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("wpg_allocation_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  wpg::testing::AnalyticRig rig;
  const auto w0 = wpg::SymmetricStroke::square();
  wpg::Learner learner(rig, wpg::SymmetricStroke(),
                       wpg::StrokeLearningParams{.learning_rate = 0.05}.shell_optimizer(w0),
                       {.trials = 60});
  learner.set_log(dir / "log.csv", true);
  learner.set_checkpoint(dir / "run.ckpt");
  long at_trial_10 = 0;
  long at_trial_60 = 0;
  const auto summary = learner.run([&](const wpg::TrialResult& r) {
    if (r.trial == 10) {
      at_trial_10 = wpg::testing::allocation_count();
      Eigen::internal::set_is_malloc_allowed(false);
    }
    if (r.trial == 60) {
      Eigen::internal::set_is_malloc_allowed(true);
      at_trial_60 = wpg::testing::allocation_count();
    }
    return true;
  });
  std::filesystem::remove_all(dir);
  EXPECT_EQ(summary.ok, 60u);
  EXPECT_EQ(at_trial_60 - at_trial_10, 0);
}

}  // namespace
