// wpg-carriage [DIR]: learns the paper's stroke, from the smoothed square wave, on the towing
// carriage of carriage_rig.hpp: 200 one-flap trials of the inverse cost of transport with the
// preset of wpg::StrokeLearningParams. The trial log and the checkpoint go into DIR (default
// out/carriage); run it again on DIR to continue an interrupted run. Prints the first and the
// last trial's reward. Exit codes: 0 done, 1 runtime error, 2 usage error, 3 rig fault.
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>

#include "carriage_rig.hpp"
#include "wpg_tool.hpp"
#include <wpg/wpg.hpp>

int main(int argc, char** argv) {
  wpg_tool::App app{
      "wpg-carriage: learns the paper's stroke on the simulated towing carriage of "
      "carriage_rig.hpp (200 one-flap trials); run it again on DIR to continue."};
  app.describe("wpg-carriage", {"wpg-carriage", "wpg-carriage out/carriage2"});
  std::string dir_name = "out/carriage";
  app.add_option("DIR", dir_name, "directory of the trial log and the checkpoint")
      ->check(wpg_tool::path())
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const wpg_tool::Exit& e) {
    return e.code;
  }
  const std::filesystem::path dir = dir_name;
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
