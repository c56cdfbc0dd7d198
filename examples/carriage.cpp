// wpg-carriage [DIR]: learns the paper's stroke, from the smoothed square wave, on the towing
// carriage of carriage_rig.hpp: 200 one-flap trials of the inverse cost of transport with the
// preset of wpg::StrokeLearningParams. The trial log and the checkpoint go into DIR (default
// out/carriage); run it again on DIR to continue an interrupted run. Prints the first and the
// last trial's reward. Exit codes: 0 done, 1 runtime error, 2 usage error, 3 rig fault.
#include <exception>
#include <filesystem>
#include <iostream>

#include "carriage_rig.hpp"
#include <wpg/wpg.hpp>

int main(int argc, char** argv) {
  if (argc > 2 || (argc == 2 && argv[1][0] == '-')) {
    std::cerr << "usage: wpg-carriage [DIR]   (default DIR: out/carriage)\n"
                 "exit codes: 0 done, 1 runtime error, 2 usage error, 3 rig fault\n";
    return 2;
  }
  const std::filesystem::path dir = argc == 2 ? argv[1] : "out/carriage";
  try {
    std::filesystem::create_directories(dir);
    CarriageRig rig;
    const auto w0 = wpg::SymmetricStroke::square();
    wpg::Learner learner(rig, wpg::SymmetricStroke(),
                         wpg::StrokeLearningParams{}.shell_optimizer(w0),
                         wpg::LearnerParams{.trials = 200, .seed = 7, .config = "wpg-carriage"});
    learner.set_log(dir / "log.csv");
    learner.set_checkpoint(dir / "run.ckpt");
    if (std::filesystem::exists(dir / "run.ckpt"))
      learner.resume();
    const wpg::RunSummary summary = learner.run();
    const auto rows = wpg::TrialLog::read(dir / "log.csv");
    std::cout << "trial 1: reward " << rows.front().reward << "; trial " << rows.back().trial
              << ": reward " << rows.back().reward << '\n';
    return summary.reason == wpg::StopReason::rig_fault ? 3 : 0;
  } catch (const std::exception& e) {
    std::cerr << "wpg-carriage: " << e.what() << '\n';
    return 1;
  }
}
