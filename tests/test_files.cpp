// TrialLog and Checkpoint on their own: the CSV format, cut-back on resume, reading back, and the
// atomic checkpoint. tests/CMakeLists.txt builds this file twice, the second time with
// WPG_PORTABLE_FILES, so that the standard-C++ path of detail/file_io.hpp (the one a non-POSIX
// system compiles) is tested too.
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <string_view>

#include <gtest/gtest.h>

#include "support/temp_dir.hpp"
#include <wpg/learning/checkpoint.hpp>
#include <wpg/learning/trial_log.hpp>

namespace {

using wpg::testing::read;
using wpg::testing::TempDir;
constexpr std::array<std::string_view, 1> kSpeed{"speed_m_s"};

wpg::TrialResult result(std::uint64_t trial, double reward) {
  wpg::TrialResult r;
  r.trial = trial;
  r.reward = reward;
  r.baseline = 0.5;
  r.w = Eigen::Vector3d(1.0, -0.25, 1e-300);
  r.z = Eigen::Vector3d(0.1, 0.2, -0.3);
  r.diagnostics[0] = 2.5;
  return r;
}

TEST(TrialLog, HeaderFollowsTheDimensionAndTheRewardsDiagnostics) {
  EXPECT_EQ(wpg::TrialLog::header(3, kSpeed),
            "trial,reward,baseline,w1,w2,w3,z1,z2,z3,status,speed_m_s,detail");
  EXPECT_EQ(wpg::TrialLog::header(1, {}), "trial,reward,baseline,w1,z1,status,detail");
}

TEST(TrialLog, RowsRoundTripThroughRead) {
  TempDir dir;
  const auto path = dir.path / "log.csv";
  {
    wpg::TrialLog log(3, kSpeed);
    log.create(path, false);
    log.append(result(1, 0.1 + 0.2));
    wpg::TrialResult bad = result(2, std::numeric_limits<double>::quiet_NaN());
    bad.status = wpg::TrialStatus::rejected;
    bad.detail = "peak |z'| 0.9, limit 0.8\nsecond line";
    log.append(bad);
  }
  EXPECT_EQ(read(path),
            "trial,reward,baseline,w1,w2,w3,z1,z2,z3,status,speed_m_s,detail\n"
            "1,0.30000000000000004,0.5,1,-0.25,1e-300,0.1,0.2,-0.3,ok,2.5,\n"
            "2,nan,0.5,1,-0.25,1e-300,0.1,0.2,-0.3,rejected,2.5,peak |z'| 0.9; limit 0.8;second "
            "line\n");
  const auto rows = wpg::TrialLog::read(path);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].trial, 1u);
  EXPECT_EQ(rows[0].reward, 0.1 + 0.2);  // exact: shortest round-trip text
  EXPECT_EQ(rows[0].w, Eigen::VectorXd(Eigen::Vector3d(1.0, -0.25, 1e-300)));
  EXPECT_EQ(rows[0].z, Eigen::VectorXd(Eigen::Vector3d(0.1, 0.2, -0.3)));
  EXPECT_EQ(rows[0].status, "ok");
  ASSERT_EQ(rows[0].diagnostics.size(), 1u);
  EXPECT_EQ(rows[0].diagnostics[0], 2.5);
  EXPECT_TRUE(std::isnan(rows[1].reward));
  EXPECT_EQ(rows[1].status, "rejected");
  EXPECT_EQ(rows[1].detail, "peak |z'| 0.9; limit 0.8;second line");
}

TEST(TrialLog, CreateRefusesAnExistingFileUnlessOverwriting) {
  TempDir dir;
  const auto path = dir.path / "log.csv";
  std::ofstream(path) << "precious\n";
  wpg::TrialLog log(3, kSpeed);
  try {
    log.create(path, false);
    ADD_FAILURE() << "an existing log was replaced";
  } catch (const wpg::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("exists"), std::string::npos) << e.what();
  }
  EXPECT_EQ(read(path), "precious\n");
  log.create(path, true);
  EXPECT_EQ(read(path), log.header() + "\n");
}

TEST(TrialLog, ResumeKeepsTheCheckpointedRowsAndDropsATornLine) {
  TempDir dir;
  const auto path = dir.path / "log.csv";
  {
    wpg::TrialLog log(3, kSpeed);
    log.create(path, false);
    for (std::uint64_t t = 1; t <= 4; ++t)
      log.append(result(t, double(t)));
  }
  const std::string four = read(path);
  std::ofstream(path, std::ios::app) << "5,0.5,0.5,1";  // a kill in the middle of a row
  wpg::TrialLog log(3, kSpeed);
  log.resume(path, 4);
  EXPECT_EQ(read(path), four);
  log.append(result(5, 5.0));
  EXPECT_EQ(wpg::TrialLog::read(path).size(), 5u);
  log.resume(path, 2);  // a checkpoint one row behind the log keeps its own rows
  EXPECT_EQ(wpg::TrialLog::read(path).size(), 2u);
  EXPECT_THROW(log.resume(path, 3), wpg::FormatError);  // fewer rows than the checkpoint
  EXPECT_THROW(wpg::TrialLog(2, kSpeed).resume(path, 1), wpg::FormatError);  // another header
  EXPECT_THROW(log.resume(dir.path / "missing.csv", 0), wpg::IoError);
}

TEST(TrialLog, ReadNamesTheLineAndCellOfABadNumber) {
  TempDir dir;
  const auto path = dir.path / "log.csv";
  std::ofstream(path) << wpg::TrialLog::header(1, {}) << "\n1,0.5,0.5,x,0,ok,\n";
  try {
    (void)wpg::TrialLog::read(path);
    ADD_FAILURE() << "a bad cell was read";
  } catch (const wpg::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("line 2, w1: 'x' is not a number"), std::string::npos)
        << e.what();
  }
  std::ofstream(path) << "not,a,log\n";
  EXPECT_THROW((void)wpg::TrialLog::read(path), wpg::FormatError);
}

TEST(TrialLog, ReadRefusesWhatTheLogNeverHolds) {
  // Each of these was read as a row before: an empty or out-of-range trial number (as trial 0),
  // a status that is none of TrialStatus's, and a header whose z columns are misnamed.
  TempDir dir;
  const auto path = dir.path / "log.csv";
  const std::string header = wpg::TrialLog::header(1, kSpeed);
  const auto refused = [&](const std::string& text, std::string_view why) {
    std::ofstream(path, std::ios::trunc) << text;
    try {
      (void)wpg::TrialLog::read(path);
      ADD_FAILURE() << "read: " << text;
    } catch (const wpg::FormatError& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  };
  refused(header + "\n,0.5,0.5,1,0,ok,2,\n", "line 2, trial: '' is not a trial number");
  refused(header + "\n18446744073709551616,0.5,0.5,1,0,ok,2,\n", "is not a trial number");
  refused(header + "\n1,0.5,0.5,1,0,done,2,\n", "line 2, status: 'done' is not a trial status");
  refused("trial,reward,baseline,w1,q1,status,speed_m_s,detail\n", "trial log header");
  // The largest trial number and every status are still read.
  std::ofstream(path, std::ios::trunc) << header << "\n18446744073709551615,0.5,0.5,1,0,ok,2,\n"
                                       << "2,nan,nan,1,0,rig_fault,nan,timeout\n";
  const auto rows = wpg::TrialLog::read(path);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].trial, std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(rows[1].status, "rig_fault");
}

TEST(Checkpoint, SaveReplacesTheFileAndLoadReadsItBack) {
  TempDir dir;
  wpg::Checkpoint checkpoint(dir.path / "run.ckpt");
  checkpoint.save([](std::ostream& os) { os << "state 1\n"; });
  checkpoint.save([](std::ostream& os) { os << "state 2\n"; });
  EXPECT_EQ(read(dir.path / "run.ckpt"), "wpg.checkpoint 2\nstate 2\n");
  std::string state;
  checkpoint.load([&](std::istream& is, const std::string& where) {
    EXPECT_NE(where.find("run.ckpt"), std::string::npos);
    is >> state >> state;
  });
  EXPECT_EQ(state, "2");
#ifndef WPG_PORTABLE_FILES
  // The exchange leaves the previous version in the temporary file (no truncation to zero).
  EXPECT_EQ(read(dir.path / "run.ckpt.tmp"), "wpg.checkpoint 2\nstate 1\n");
#endif
}

TEST(Checkpoint, AnotherFormatVersionOrNoFileIsRefusedByName) {
  TempDir dir;
  const auto path = dir.path / "run.ckpt";
  std::ofstream(path) << "wpg.checkpoint 1\nstate 1\n";
  const wpg::Checkpoint checkpoint(path);
  try {
    checkpoint.load([](std::istream&, const std::string&) {});
    ADD_FAILURE() << "a version 1 checkpoint was read";
  } catch (const wpg::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("format version 1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(wpg::Checkpoint(dir.path / "none").load([](std::istream&, const std::string&) {}),
               wpg::IoError);
}

}  // namespace
