#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "analytic_rig.hpp"
#include "support/error_message.hpp"
#include "support/temp_dir.hpp"
#include <wpg/wpg.hpp>

namespace {

namespace fs = std::filesystem;
using wpg::testing::AnalyticRig;
using wpg::testing::lines;
using wpg::testing::read;
using wpg::testing::TempDir;
using Optimizer = wpg::ShellWeightPerturbation<5>;
using Learner = wpg::Learner<AnalyticRig, wpg::SymmetricStroke, wpg::CostOfTransport, Optimizer>;

const wpg::SymmetricStroke kStroke({.amplitude_m = 0.03, .period_s = 1.0});

/// `checkpoint`'s text with its state replaced by `edit(state)` and sealed again with a matching
/// checksum, as a hand edit that also fixes the checksum would leave it: what restore() checks.
template <class Edit>
void learner_test_edit_checkpoint(const fs::path& checkpoint, Edit&& edit) {
  const std::string text = read(checkpoint);
  const std::size_t begin = text.find('\n') + 1;
  std::string state = text.substr(begin, text.rfind("checksum ") - begin);
  edit(state);
  wpg::Checkpoint(checkpoint).save([&](std::ostream& os) { os << state; });
}

Optimizer make_optimizer() {
  const auto w0 = wpg::SymmetricStroke::square();
  return Optimizer(w0, wpg::ShellSampler<5>(0.04 * w0.norm()),
                   {.learning_rate = 0.05, .goal = wpg::Goal::maximize, .fixed_norm = w0.norm()});
}

TEST(Learner, LearnsTowardsTheTriangleOnTheAnalyticRig) {
  AnalyticRig rig;
  Learner learner(rig, kStroke, make_optimizer(), {.trials = 300});
  const double start = rig.reward_of(kStroke.waveform(wpg::SymmetricStroke::square()));
  const double best = rig.reward_of(kStroke.waveform(wpg::SymmetricStroke::triangle()));
  const auto summary = learner.run();
  EXPECT_EQ(summary.reason, wpg::StopReason::completed);
  EXPECT_EQ(summary.trials, 300u);
  EXPECT_EQ(summary.ok, 300u);
  const double end = rig.reward_of(kStroke.waveform(learner.optimizer().parameters()));
  // The measured reward tracks the closed form, and learning closes most of the gap.
  EXPECT_NEAR(learner.last_result().reward, end, 0.05 * end);
  EXPECT_GT(end, start + 0.8 * (best - start))
      << start << " -> " << end << " (best " << best << ")";
}

TEST(Learner, WritesOneFlushedRowPerTrial) {
  TempDir dir;
  AnalyticRig rig;
  Learner learner(rig, kStroke, make_optimizer(), {.trials = 20});
  learner.set_log(dir.path / "log.csv");
  std::size_t rows_seen_in_callback = 0;
  learner.run([&](const wpg::TrialResult& r) {
    rows_seen_in_callback = lines(dir.path / "log.csv").size() - 1;
    EXPECT_EQ(rows_seen_in_callback, r.trial);  // flushed before the callback
    return true;
  });
  const auto rows = lines(dir.path / "log.csv");
  ASSERT_EQ(rows.size(), 21u);
  EXPECT_EQ(rows[0], learner.log_header());
  EXPECT_EQ(rows[0].substr(0, 54), "trial,reward,baseline,w1,w2,w3,w4,w5,z1,z2,z3,z4,z5,st");
  for (std::size_t i = 1; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].substr(0, rows[i].find(',')), std::to_string(i));
    EXPECT_EQ(std::count(rows[i].begin(), rows[i].end(), ','), 16);
    EXPECT_NE(rows[i].find(",ok,"), std::string::npos);
  }
}

// Resume: a run stopped at trial 70 (with the log one row ahead of the checkpoint and a torn
// line, as a kill between the two writes leaves it) and resumed gives the same log and the same
// final parameters, bit for bit, as a run that never stopped.
TEST(Learner, ResumedRunIsBitIdenticalToAnUninterruptedOne) {
  TempDir dir;
  const wpg::LearnerParams params{.trials = 150, .durable = false, .config = "test-config"};
  AnalyticRig rig_a;
  Learner uninterrupted(rig_a, kStroke, make_optimizer(), params);
  uninterrupted.set_log(dir.path / "a.csv");
  uninterrupted.set_checkpoint(dir.path / "a.ckpt");
  uninterrupted.run();

  {
    AnalyticRig rig_b;
    Learner first(rig_b, kStroke, make_optimizer(), params);
    first.set_log(dir.path / "b.csv");
    first.set_checkpoint(dir.path / "b.ckpt");
    const auto summary = first.run([](const wpg::TrialResult& r) { return r.trial < 70; });
    EXPECT_EQ(summary.reason, wpg::StopReason::callback);
    EXPECT_EQ(summary.trials, 70u);
  }
  {
    std::ofstream torn(dir.path / "b.csv", std::ios::app);
    torn << "71,0.1,0.1,1,1,1\n72,0.2";  // rows the checkpoint never saw
  }
  AnalyticRig rig_c;  // a fresh process: the rig's state comes from the checkpoint
  Learner resumed(rig_c, kStroke, make_optimizer(), params);
  resumed.set_log(dir.path / "b.csv");
  resumed.set_checkpoint(dir.path / "b.ckpt");
  resumed.resume();
  EXPECT_EQ(resumed.trials_done(), 70u);
  const auto summary = resumed.run();
  EXPECT_EQ(summary.reason, wpg::StopReason::completed);
  EXPECT_EQ(summary.trials, 150u);
  EXPECT_EQ(read(dir.path / "b.csv"), read(dir.path / "a.csv"));
  EXPECT_EQ(read(dir.path / "b.ckpt"), read(dir.path / "a.ckpt"));
  EXPECT_EQ(resumed.optimizer().parameters(), uninterrupted.optimizer().parameters());
}

TEST(Learner, StateSavedAsTextLoadsIntoAFreshLearnerAndCorruptTextChangesNothing) {
  const wpg::LearnerParams params{.trials = 20, .config = "state-config"};
  AnalyticRig rig_a;
  Learner original(rig_a, kStroke, make_optimizer(), params);
  original.run([](const wpg::TrialResult& r) { return r.trial < 7; });
  std::ostringstream saved;
  original.save(saved);

  AnalyticRig rig_b;
  Learner restored(rig_b, kStroke, make_optimizer(), params);
  std::ostringstream fresh;
  restored.save(fresh);
  std::istringstream torn(saved.str().substr(0, saved.str().size() / 2));
  EXPECT_THROW(restored.restore(torn), wpg::FormatError);
  std::ostringstream after_refusal;
  restored.save(after_refusal);
  EXPECT_EQ(after_refusal.str(), fresh.str());

  std::istringstream text(saved.str());
  restored.restore(text);
  EXPECT_EQ(restored.trials_done(), 7u);
  EXPECT_EQ(restored.optimizer().parameters(), original.optimizer().parameters());
  std::ostringstream again;
  restored.save(again);
  EXPECT_EQ(again.str(), saved.str());
  // Both go on from there with the same candidates.
  restored.run();
  original.run();
  EXPECT_EQ(restored.optimizer().parameters(), original.optimizer().parameters());
}

TEST(Learner, RefusesToResumeADifferentRunOrClobberALog) {
  TempDir dir;
  AnalyticRig rig;
  {
    Learner learner(rig, kStroke, make_optimizer(), {.trials = 5, .config = "eta=4"});
    learner.set_log(dir.path / "log.csv");
    learner.set_checkpoint(dir.path / "run.ckpt");
    learner.run();
  }
  const std::string log_before = read(dir.path / "log.csv");
  Learner again(rig, kStroke, make_optimizer(), {.trials = 5, .config = "eta=4"});
  again.set_log(dir.path / "log.csv");
  EXPECT_THROW(again.run(), wpg::IoError);
  EXPECT_EQ(read(dir.path / "log.csv"), log_before);

  Learner other(rig, kStroke, make_optimizer(), {.trials = 5, .config = "eta=8"});
  other.set_checkpoint(dir.path / "run.ckpt");
  try {
    other.resume();
    FAIL() << "expected FormatError";
  } catch (const wpg::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("configured as 'eta=4', not 'eta=8'"), std::string::npos);
  }
  Learner missing(rig, kStroke, make_optimizer(), {.trials = 5});
  missing.set_checkpoint(dir.path / "nope.ckpt");
  EXPECT_THROW(missing.resume(), wpg::IoError);
}

TEST(Learner, StrokeBeyondTheEnvelopeIsRejectedBeforeTheRig) {
  TempDir dir;
  AnalyticRig rig;
  // The square's peak speed is 0.42 m/s, the sine's 0.19 m/s: this envelope rejects the start.
  Learner learner(
      rig, kStroke, make_optimizer(),
      {.trials = 30, .envelope = wpg::SafetyEnvelopeParams{.max_abs_velocity_m_s = 0.3}});
  learner.set_log(dir.path / "log.csv");
  const auto summary = learner.run();
  EXPECT_EQ(summary.rejected, 30u);
  EXPECT_EQ(rig.m_runs, 0);  // nothing reached the rig
  EXPECT_EQ(learner.optimizer().parameters(), make_optimizer().parameters());
  const auto rows = lines(dir.path / "log.csv");
  ASSERT_EQ(rows.size(), 31u);
  EXPECT_NE(rows[1].find(",rejected,"), std::string::npos);
  EXPECT_NE(rows[1].find("peak |z'| 0.4"), std::string::npos);
  EXPECT_NE(rows[1].find("exceeds the limit 0.3"), std::string::npos);
}

TEST(Learner, BrokenSamplesAndRecoverableFaultsAreLoggedAndSkipped) {
  TempDir dir;
  AnalyticRig rig;
  rig.m_broken_sample_at = {3, 7};
  rig.m_recoverable_at = {5};
  Learner learner(rig, kStroke, make_optimizer(), {.trials = 10});
  learner.set_log(dir.path / "log.csv");
  std::vector<Optimizer::VectorType> w;
  const auto summary = learner.run([&](const wpg::TrialResult& r) {
    w.push_back(r.w);
    return true;
  });
  EXPECT_EQ(summary.reason, wpg::StopReason::completed);
  EXPECT_EQ(summary.ok, 7u);
  EXPECT_EQ(summary.invalid, 2u);
  EXPECT_EQ(summary.faults, 1u);
  const auto rows = lines(dir.path / "log.csv");
  EXPECT_NE(rows[3].find(",invalid_measurement,"), std::string::npos);
  EXPECT_NE(rows[3].find("force_n["), std::string::npos);  // names the bad sample
  EXPECT_NE(rows[5].find(",rig_fault,"), std::string::npos);
  EXPECT_NE(rows[5].find("timeout: injected timeout"), std::string::npos);
  // Skipped trials never move w.
  EXPECT_EQ(w[2], w[1]);
  EXPECT_EQ(w[4], w[3]);
  EXPECT_EQ(w[6], w[5]);
  EXPECT_NE(w[1], w[0]);
}

TEST(Learner, UnrecoverableFaultStopsWithAConsistentCheckpoint) {
  TempDir dir;
  const wpg::LearnerParams params{.trials = 12};
  AnalyticRig rig;
  rig.m_unrecoverable_at = {6};
  {
    Learner learner(rig, kStroke, make_optimizer(), params);
    learner.set_log(dir.path / "log.csv");
    learner.set_checkpoint(dir.path / "run.ckpt");
    const auto summary = learner.run();
    EXPECT_EQ(summary.reason, wpg::StopReason::rig_fault);
    ASSERT_TRUE(summary.fault.has_value());
    EXPECT_EQ(summary.fault->code, wpg::RigFaultCode::emergency_stop);
    EXPECT_EQ(summary.trials, 6u);
    EXPECT_GE(rig.m_stops, 1);  // brought to rest
  }
  EXPECT_EQ(lines(dir.path / "log.csv").size(), 7u);
  rig.m_unrecoverable_at.clear();  // the operator cleared the fault
  Learner resumed(rig, kStroke, make_optimizer(), params);
  resumed.set_log(dir.path / "log.csv");
  resumed.set_checkpoint(dir.path / "run.ckpt");
  resumed.resume();
  EXPECT_EQ(resumed.run().reason, wpg::StopReason::completed);
  EXPECT_EQ(lines(dir.path / "log.csv").size(), 13u);
}

TEST(Learner, AStrokeTheRigRefusesIsLoggedAsRejectedAndTheRunGoesOn) {
  TempDir dir;
  AnalyticRig rig;
  rig.limits().max_abs_velocity_m_s = 0.2;  // the envelope allows 0.8 m/s, the rig does not
  Learner learner(
      rig, kStroke, make_optimizer(),
      {.trials = 4, .envelope = wpg::SafetyEnvelopeParams{.max_abs_velocity_m_s = 0.8}});
  learner.set_log(dir.path / "log.csv");
  const auto w0 = learner.optimizer().parameters();
  const auto summary = learner.run();
  EXPECT_EQ(summary.reason, wpg::StopReason::completed);
  EXPECT_EQ(summary.rejected, 4u);
  EXPECT_EQ(rig.m_runs, 0);  // refused before anything moved
  EXPECT_EQ(rig.m_stops, 1);
  EXPECT_EQ(learner.optimizer().parameters(), w0);
  const auto rows = lines(dir.path / "log.csv");
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_NE(rows[1].find(",rejected,"), std::string::npos) << rows[1];
  EXPECT_NE(rows[1].find("max_abs_velocity_m_s"), std::string::npos) << rows[1];
}

TEST(Learner, AnExceptionLeavingRunStopsTheRigAndKeepsTheFilesConsistent) {
  TempDir dir;
  AnalyticRig rig;
  rig.m_throw_at = {3};
  Learner learner(rig, kStroke, make_optimizer(), {.trials = 6});
  learner.set_log(dir.path / "log.csv");
  learner.set_checkpoint(dir.path / "run.ckpt");
  EXPECT_THROW(learner.run(), wpg::IoError);
  EXPECT_EQ(rig.m_stops, 1);
  EXPECT_EQ(lines(dir.path / "log.csv").size(), 3u);  // header + the two trials before
  EXPECT_EQ(learner.trials_done(), 2u);
  EXPECT_NE(read(dir.path / "run.ckpt").find("trial 2\n"), std::string::npos);
}

// A streak of recoverable faults is part of the checkpoint: killed mid-streak and resumed, a run
// stops at the same trial as one that never stopped. After a stop for faults, the resumed run
// starts a fresh streak (a person has acted).
TEST(Learner, AFaultStreakSurvivesAResume) {
  TempDir dir;
  const wpg::LearnerParams params{.trials = 20, .max_consecutive_faults = 5};
  const std::set<long> faults = {3, 4, 5, 6, 7, 8, 9};
  const auto run = [&](const std::string& name, std::uint64_t kill_after) {
    AnalyticRig rig;
    rig.m_recoverable_at = faults;
    std::optional<Learner> learner;
    learner.emplace(rig, kStroke, make_optimizer(), params);
    learner->set_log(dir.path / (name + ".csv"));
    learner->set_checkpoint(dir.path / (name + ".ckpt"));
    auto summary = learner->run([&](const wpg::TrialResult& r) { return r.trial != kill_after; });
    if (summary.reason == wpg::StopReason::callback) {
      learner.emplace(rig, kStroke, make_optimizer(), params);
      learner->set_log(dir.path / (name + ".csv"));
      learner->set_checkpoint(dir.path / (name + ".ckpt"));
      learner->resume();
      summary = learner->run();
    }
    return summary;
  };
  const auto whole = run("whole", 0);
  const auto resumed = run("resumed", 5);  // killed with 3 faults in a row
  EXPECT_EQ(whole.reason, wpg::StopReason::rig_fault);
  EXPECT_EQ(whole.trials, 7u);
  EXPECT_EQ(resumed.reason, wpg::StopReason::rig_fault);
  EXPECT_EQ(resumed.trials, 7u);
  EXPECT_EQ(read(dir.path / "resumed.csv"), read(dir.path / "whole.csv"));
  EXPECT_EQ(read(dir.path / "resumed.ckpt"), read(dir.path / "whole.ckpt"));

  AnalyticRig rig;  // the fault persists for two more runs: a fresh streak of 2 goes on
  rig.m_recoverable_at = {1, 2};
  Learner after(rig, kStroke, make_optimizer(), params);
  after.set_log(dir.path / "whole.csv");
  after.set_checkpoint(dir.path / "whole.ckpt");
  after.resume();
  EXPECT_EQ(after.run().reason, wpg::StopReason::completed);
}

// The trial that completes a streak resets it in its own checkpoint, so there is no moment at
// which a kill leaves a full streak behind: the resume after the stop starts a fresh streak, and
// a streak at or beyond the limit in a checkpoint is corrupt.
TEST(Learner, TheStoppingTrialsCheckpointHoldsAFreshStreak) {
  TempDir dir;
  const wpg::LearnerParams params{.trials = 8, .max_consecutive_faults = 3};
  AnalyticRig rig;
  rig.m_recoverable_at = {1, 2, 3};
  {
    Learner learner(rig, kStroke, make_optimizer(), params);
    learner.set_checkpoint(dir.path / "run.ckpt");
    EXPECT_EQ(learner.run().reason, wpg::StopReason::rig_fault);
    EXPECT_EQ(learner.trials_done(), 3u);
  }
  const std::string stopped = read(dir.path / "run.ckpt");
  ASSERT_NE(stopped.find("consecutive_faults 0\n"), std::string::npos);
  const auto resume_with = [&](const std::string& streak) {
    std::ofstream(dir.path / "run.ckpt") << stopped;
    learner_test_edit_checkpoint(dir.path / "run.ckpt", [&](std::string& state) {
      state.replace(state.find("consecutive_faults 0"), 20, "consecutive_faults " + streak);
    });
    AnalyticRig healthy;
    healthy.m_recoverable_at = {1, 2};  // two more faults: within a fresh streak of 3
    Learner learner(healthy, kStroke, make_optimizer(), params);
    learner.set_checkpoint(dir.path / "run.ckpt");
    learner.resume();
    return learner.run().reason;
  };
  EXPECT_EQ(resume_with("0"), wpg::StopReason::completed);
  EXPECT_THROW(resume_with("3"), wpg::FormatError);
  EXPECT_THROW(resume_with("4"), wpg::FormatError);
}

TEST(Learner, AnOlderCheckpointFormatIsRefusedByName) {
  TempDir dir;
  AnalyticRig rig;
  {
    Learner learner(rig, kStroke, make_optimizer(), {.trials = 2});
    learner.set_checkpoint(dir.path / "run.ckpt");
    (void)learner.run();
  }
  std::string text = read(dir.path / "run.ckpt");
  text.replace(text.find("wpg.checkpoint 3"), 16, "wpg.checkpoint 2");
  std::ofstream(dir.path / "run.ckpt") << text;
  Learner learner(rig, kStroke, make_optimizer(), {.trials = 4});
  learner.set_checkpoint(dir.path / "run.ckpt");
  try {
    learner.resume();
    FAIL() << "accepted a version-2 checkpoint";
  } catch (const wpg::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("format version 2"), std::string::npos) << e.what();
  }
}

// A real checkpoint cut at every length is refused by name (f48c527, without an end marker or a
// checksum, resumed from 20 of 1086 lengths, most with another generator state); so is one
// with trailing garbage or one edited digit.
TEST(Learner, ATornCheckpointIsNeverResumed) {
  TempDir dir;
  AnalyticRig rig;
  const wpg::LearnerParams params{.trials = 3, .config = "torn"};
  {
    Learner learner(rig, kStroke, make_optimizer(), params);
    learner.set_checkpoint(dir.path / "run.ckpt");
    (void)learner.run();
  }
  const std::string whole = read(dir.path / "run.ckpt");
  ASSERT_GT(whole.size(), 500u);
  std::vector<std::string> bad{whole + "garbage\n", whole + " "};
  for (std::size_t length = 0; length < whole.size(); ++length)
    bad.push_back(whole.substr(0, length));
  std::string edited = whole;
  edited[edited.find("rng ") + 4] = edited[edited.find("rng ") + 4] == '1' ? '2' : '1';
  bad.push_back(edited);
  std::size_t accepted = 0;
  for (const std::string& text : bad) {
    std::ofstream(dir.path / "run.ckpt", std::ios::binary | std::ios::trunc) << text;
    Learner learner(rig, kStroke, make_optimizer(), params);
    learner.set_checkpoint(dir.path / "run.ckpt");
    const std::string message =
        wpg::testing::error_message<wpg::FormatError>([&] { learner.resume(); });
    accepted += message.find("torn or edited checkpoint") == std::string::npos;
  }
  EXPECT_EQ(accepted, 0u);
  std::ofstream(dir.path / "run.ckpt", std::ios::binary | std::ios::trunc) << whole;
  Learner learner(rig, kStroke, make_optimizer(), params);
  learner.set_checkpoint(dir.path / "run.ckpt");
  learner.resume();
  EXPECT_EQ(learner.trials_done(), 3u);
}

// The checkpoint covers its log: a log of another run with as many rows, or one whose trial
// column was edited, is refused by name at resume, and both files are left as they were.
TEST(Learner, ResumeRefusesALogTheCheckpointDoesNotCover) {
  TempDir dir;
  const auto run = [&](const std::string& name, std::uint64_t seed) {
    AnalyticRig rig;
    Learner learner(rig, kStroke, make_optimizer(), {.trials = 4, .seed = seed});
    learner.set_log(dir.path / (name + ".csv"));
    learner.set_checkpoint(dir.path / (name + ".ckpt"));
    (void)learner.run();
  };
  run("a", 1);
  run("b", 2);
  std::string edited = read(dir.path / "a.csv");
  edited.replace(edited.find("\n2,"), 3, "\n7,");
  for (const std::string& log : {read(dir.path / "b.csv"), edited}) {
    std::ofstream(dir.path / "a.csv") << log;
    const std::string checkpoint = read(dir.path / "a.ckpt");
    AnalyticRig rig;
    Learner learner(rig, kStroke, make_optimizer(), {.trials = 8, .seed = 1});
    learner.set_log(dir.path / "a.csv");
    learner.set_checkpoint(dir.path / "a.ckpt");
    learner.resume();
    EXPECT_NE(wpg::testing::error_message<wpg::FormatError>([&] {
                (void)learner.run();
              }).find("are not the ones the checkpoint covers"),
              std::string::npos);
    EXPECT_EQ(read(dir.path / "a.csv"), log);
    EXPECT_EQ(read(dir.path / "a.ckpt"), checkpoint);
  }
}

// No two outputs on one path: the log as the checkpoint or as its temporary file, and the other
// way round, are refused before anything is written.
TEST(Learner, RefusesALogAndACheckpointOnOnePath) {
  TempDir dir;
  AnalyticRig rig;
  const auto x = dir.path / "x.csv";
  for (const auto& [log, checkpoint] :
       {std::pair{x, x}, std::pair{x, dir.path / "x.csv.tmp"}, std::pair{dir.path / "x.csv.tmp", x},
        std::pair{x, dir.path / "sub" / ".." / "x.csv"}}) {
    Learner learner(rig, kStroke, make_optimizer(), {.trials = 2});
    learner.set_log(log);
    EXPECT_NE(wpg::testing::error_message<wpg::InvalidArgument>([&] {
                learner.set_checkpoint(checkpoint);
              }).find("are the same file"),
              std::string::npos);
    Learner other(rig, kStroke, make_optimizer(), {.trials = 2});
    other.set_checkpoint(checkpoint);
    EXPECT_THROW(other.set_log(log), wpg::InvalidArgument);
  }
  EXPECT_TRUE(fs::is_empty(dir.path));
}

// One run at a time on a checkpoint: a second learner in the same process is refused at once,
// by name, while the first lives.
TEST(Learner, ASecondLearnerOnTheSameCheckpointIsRefused) {
  TempDir dir;
  AnalyticRig rig;
  Learner first(rig, kStroke, make_optimizer(), {.trials = 2});
  first.set_checkpoint(dir.path / "run.ckpt");
  (void)first.run();
  Learner second(rig, kStroke, make_optimizer(), {.trials = 4});
  EXPECT_NE(wpg::testing::error_message<wpg::IoError>([&] {
              second.set_checkpoint(dir.path / "run.ckpt");
            }).find("is in use by another run"),
            std::string::npos);
}

TEST(Learner, RejectsBadParameters) {
  AnalyticRig rig;
  EXPECT_THROW(Learner(rig, kStroke, make_optimizer(), {.trials = 0}), wpg::InvalidArgument);
  EXPECT_THROW(Learner(rig, kStroke, make_optimizer(), {.periods_per_trial = 0}),
               wpg::InvalidArgument);
  EXPECT_THROW(Learner(rig, kStroke, make_optimizer(), {.settling_periods = -1}),
               wpg::InvalidArgument);
  EXPECT_THROW(Learner(rig, wpg::SymmetricStroke({.amplitude_m = 0.2}), make_optimizer(), {}),
               wpg::InvalidArgument);
  EXPECT_THROW(Learner(rig, wpg::SymmetricStroke({.period_s = 1.0025}), make_optimizer(), {}),
               wpg::InvalidArgument);
  // Requests the rig refuses whatever the stroke: refused at once, not 400 times.
  using wpg::testing::expect_invalid_argument;
  rig.limits().max_period_s = 2.0;
  expect_invalid_argument(
      [&] { Learner(rig, wpg::SymmetricStroke({.period_s = 4.0}), make_optimizer(), {}); },
      "request.period_s must be in [");
  rig.limits().max_periods = 10;
  expect_invalid_argument(
      [&] {
        Learner(rig, kStroke, make_optimizer(), {.periods_per_trial = 8, .settling_periods = 3});
      },
      "<= limits.max_periods = 10");
}

}  // namespace
