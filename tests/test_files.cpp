// TrialLog and Checkpoint on their own: the CSV format, cut-back on resume, reading back, the
// atomic checkpoint with its checksum and lock, and safe creation (no path that is not a regular
// file replaced, no link followed). tests/CMakeLists.txt builds this file twice, the second time
// with WPG_PORTABLE_FILES, so that the standard-C++ path of detail/file_io.hpp (the one a non-POSIX
// system compiles) is tested too.
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <string_view>
#include <sys/stat.h>

#include <gtest/gtest.h>

#include "support/error_message.hpp"
#include "support/temp_dir.hpp"
#include <wpg/learning/checkpoint.hpp>
#include <wpg/learning/trial_log.hpp>

namespace {

using wpg::testing::read;
using wpg::testing::TempDir;
using Fnv = wpg::detail::Fnv1a64;
constexpr std::array<std::string_view, 1> kSpeed{"speed_m_s"};

/// The first `n` lines of `text`, with their newlines.
std::string files_test_first_lines(const std::string& text, std::size_t n) {
  std::size_t end = 0;
  for (std::size_t i = 0; i < n; ++i)
    end = text.find('\n', end) + 1;
  return text.substr(0, end);
}

/// A version-3 checkpoint of `body`, sealed by hand: the format the docs describe.
std::string files_test_sealed(const std::string& body) {
  const std::string text = "wpg.checkpoint 3\n" + body;
  const auto hex = Fnv::hex(Fnv::of(text));
  return text + "checksum fnv1a64 " + std::string(hex.data(), hex.size()) + "\nend\n";
}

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
  log.resume(path, 4, Fnv::of(four));
  EXPECT_EQ(read(path), four);
  EXPECT_EQ(log.digest(), Fnv::of(four));
  log.append(result(5, 5.0));
  EXPECT_EQ(log.digest(), Fnv::of(read(path)));
  EXPECT_EQ(wpg::TrialLog::read(path).size(), 5u);
  const std::string two = files_test_first_lines(read(path), 3);
  log.resume(path, 2, Fnv::of(two));  // a checkpoint one row behind the log keeps its own rows
  EXPECT_EQ(read(path), two);
  EXPECT_THROW(log.resume(path, 3, 0), wpg::FormatError);  // fewer rows than the checkpoint
  EXPECT_THROW(wpg::TrialLog(2, kSpeed).resume(path, 1, 0), wpg::FormatError);  // another header
  EXPECT_THROW(log.resume(dir.path / "missing.csv", 0, 0), wpg::IoError);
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
  EXPECT_EQ(read(dir.path / "run.ckpt"), files_test_sealed("state 2\n"));
  std::string state;
  checkpoint.load([&](std::istream& is, const std::string& where) {
    EXPECT_NE(where.find("run.ckpt"), std::string::npos);
    is >> state >> state;
  });
  EXPECT_EQ(state, "2");
#ifndef WPG_PORTABLE_FILES
  // The exchange leaves the previous version in the temporary file (no truncation to zero).
  EXPECT_EQ(read(dir.path / "run.ckpt.tmp"), files_test_sealed("state 1\n"));
#endif
}

TEST(Checkpoint, AnotherFormatVersionOrNoFileIsRefusedByName) {
  TempDir dir;
  const auto path = dir.path / "run.ckpt";
  for (const char* version : {"1", "2"}) {
    std::ofstream(path) << "wpg.checkpoint " << version << "\nstate 1\n";
    const wpg::Checkpoint checkpoint(path);
    EXPECT_NE(wpg::testing::error_message<wpg::FormatError>([&] {
                checkpoint.load([](std::istream&, const std::string&) {});
              }).find(std::string("format version ") + version + ", but this wpg reads version 3"),
              std::string::npos);
  }
  EXPECT_THROW(wpg::Checkpoint(dir.path / "none").load([](std::istream&, const std::string&) {}),
               wpg::IoError);
}

TEST(Fnv1a64, MatchesThePublishedTestVectors) {
  EXPECT_EQ(Fnv::of(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(Fnv::of("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(Fnv::of("foobar"), 0x85944171f73967e8ULL);
  const auto hex = Fnv::hex(0x0123456789abcdefULL);
  EXPECT_EQ(std::string(hex.data(), hex.size()), "0123456789abcdef");
}

// A checkpoint cut at any length, with text after its end marker, or with one byte of its body
// changed is refused by name; the whole one is read.
TEST(Checkpoint, ATornTrailedOrEditedFileIsRefusedByName) {
  TempDir dir;
  const auto path = dir.path / "run.ckpt";
  {
    wpg::Checkpoint checkpoint(path);
    checkpoint.save([](std::ostream& os) { os << "trial 12\nrng 1 2 3 4\nweights 0.5 0.25\n"; });
  }
  const std::string whole = read(path);
  const auto load = [&](const std::string& text) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
    std::string trial;
    wpg::Checkpoint(path).load([&](std::istream& is, const std::string&) {
      std::string rest;
      is >> trial >> trial;
      std::getline(is >> std::ws, rest, '\0');
    });
    return trial;
  };
  EXPECT_EQ(load(whole), "12");
  for (std::size_t length = 0; length < whole.size(); ++length) {
    const std::string message =
        wpg::testing::error_message<wpg::FormatError>([&] { (void)load(whole.substr(0, length)); });
    EXPECT_NE(message.find("torn or edited checkpoint"), std::string::npos)
        << "length " << length << ": " << message;
  }
  for (const std::string& bad :
       {whole + "x", whole + "\n", whole.substr(0, 22) + "3" + whole.substr(23)}) {
    EXPECT_NE(wpg::testing::error_message<wpg::FormatError>([&] {
                (void)load(bad);
              }).find("resume from a backup or start a new run"),
              std::string::npos)
        << bad;
  }
  EXPECT_NE(wpg::testing::error_message<wpg::FormatError>([&] {
              std::ofstream(path) << files_test_sealed("trial 1\nextra\n");
              wpg::Checkpoint(path).load([](std::istream& is, const std::string&) {
                std::string s;
                is >> s >> s;
              });
            }).find("holds more state"),
            std::string::npos);
}

// An output path that is a directory, a link or a FIFO is refused by name, even with overwrite,
// and left as it was.
TEST(TrialLog, APathThatIsNotARegularFileIsRefusedEvenWhenOverwriting) {
  TempDir dir;
  const auto target = dir.path / "precious.txt";
  std::ofstream(target) << "precious\n";
  std::filesystem::create_directories(dir.path / "sub" / "inner");
  std::filesystem::create_symlink(target, dir.path / "link.csv");
  ASSERT_EQ(::mkfifo((dir.path / "fifo.csv").c_str(), 0644), 0);
  for (const auto& [name, kind] :
       {std::pair{"sub", "a directory"}, std::pair{"link.csv", "a symbolic link"},
        std::pair{"fifo.csv", "a FIFO"}}) {
    wpg::TrialLog log(3, kSpeed);
    const std::string message =
        wpg::testing::error_message<wpg::IoError>([&] { log.create(dir.path / name, true); });
    EXPECT_NE(message.find(std::string("is ") + kind + ", not a regular file"), std::string::npos)
        << message;
    EXPECT_FALSE(std::filesystem::exists(dir.path / (std::string(name) + ".tmp"))) << name;
    EXPECT_NE(wpg::testing::error_message<wpg::IoError>([&] {
                wpg::Checkpoint checkpoint(dir.path / name);
              }).find(kind),
              std::string::npos);
  }
  EXPECT_TRUE(std::filesystem::is_directory(dir.path / "sub" / "inner"));
  EXPECT_TRUE(std::filesystem::is_symlink(dir.path / "link.csv"));
  EXPECT_EQ(read(target), "precious\n");
}

// A link planted at a temporary name is removed, not followed: its target keeps its bytes. A
// log written once (created, overwritten, cut back) leaves no temporary file behind.
TEST(TrialLog, APlantedLinkAtATemporaryNameIsNeverFollowed) {
  TempDir dir;
  const auto target = dir.path / "precious.txt";
  std::ofstream(target) << "precious\n";
  const auto log_path = dir.path / "log.csv";
  const auto checkpoint_path = dir.path / "run.ckpt";
  std::filesystem::create_symlink(target, dir.path / "log.csv.tmp");
  std::filesystem::create_symlink(target, dir.path / "run.ckpt.tmp");
  wpg::TrialLog log(3, kSpeed);
  log.create(log_path, false);
  log.append(result(1, 1.0));
  wpg::Checkpoint checkpoint(checkpoint_path);
  checkpoint.save([](std::ostream& os) { os << "state 1\n"; });
  checkpoint.save([](std::ostream& os) { os << "state 2\n"; });
  EXPECT_EQ(read(target), "precious\n");
  EXPECT_EQ(read(checkpoint_path), files_test_sealed("state 2\n"));
  EXPECT_FALSE(std::filesystem::is_symlink(checkpoint_path));
  EXPECT_FALSE(std::filesystem::is_symlink(log_path));
  EXPECT_FALSE(std::filesystem::exists(dir.path / "log.csv.tmp"));
  log.create(log_path, true);
  EXPECT_FALSE(std::filesystem::exists(dir.path / "log.csv.tmp"));
  std::filesystem::create_directory(dir.path / "other.ckpt.tmp");  // not stale: refused
  EXPECT_NE(wpg::testing::error_message<wpg::IoError>([&] {
              wpg::Checkpoint(dir.path / "other.ckpt").save([](std::ostream&) {});
            }).find("temporary file '"),
            std::string::npos);
}

// A log from another run with as many rows, or with one cell edited, does not match the digest
// the checkpoint holds: refused by name, and the file is left as it was.
TEST(TrialLog, ResumeRefusesALogWhoseRowsAreNotTheCheckpointedOnes) {
  TempDir dir;
  const auto path = dir.path / "log.csv";
  std::uint64_t digest = 0;
  {
    wpg::TrialLog log(3, kSpeed);
    log.create(path, false);
    for (std::uint64_t t = 1; t <= 3; ++t)
      log.append(result(t, double(t)));
    digest = log.digest();
  }
  std::string text = read(path);
  const std::string edited = text.replace(text.rfind("\n3,"), 3, "\n4,");  // the trial column
  std::ofstream(path) << edited;
  wpg::TrialLog log(3, kSpeed);
  EXPECT_NE(wpg::testing::error_message<wpg::FormatError>([&] {
              log.resume(path, 3, digest);
            }).find("are not the ones the checkpoint covers"),
            std::string::npos);
  EXPECT_EQ(read(path), edited);
}

// List outputs that share a path, whatever the spelling, are refused by name.
TEST(FileIo, RequireDistinctNamesTwoOutputsOnOnePath) {
  TempDir dir;
  const wpg::detail::OutputName outputs[] = {{"trial log", dir.path / "x.csv"},
                                             {"checkpoint", dir.path / "y.ckpt"},
                                             {"plot data", dir.path / "." / "x.csv"}};
  EXPECT_NE(wpg::testing::error_message<wpg::InvalidArgument>([&] {
              wpg::detail::require_distinct(outputs);
            }).find("trial log '" + (dir.path / "x.csv").string() + "' and plot data"),
            std::string::npos);
  EXPECT_NO_THROW(wpg::detail::require_distinct(std::span(outputs).first(2)));
}

#ifndef WPG_PORTABLE_FILES
// The lock: a second checkpoint on the same file, in this process, is refused at once while the
// first lives, whether the file existed (a resume) or was created by the first's save. A
// temporary file swapped under a running checkpoint is noticed, not written through.
TEST(Checkpoint, ASecondCheckpointOnTheSameFileIsRefusedWhileTheFirstLives) {
  TempDir dir;
  const auto path = dir.path / "run.ckpt";
  {
    wpg::Checkpoint first(path);
    first.save([](std::ostream& os) { os << "state 1\n"; });
    EXPECT_NE(wpg::testing::error_message<wpg::IoError>([&] {
                wpg::Checkpoint second(path);
              }).find("is in use by another run"),
              std::string::npos);
  }
  {
    wpg::Checkpoint resumed(path);  // the first is gone: the lock with it
    EXPECT_THROW(wpg::Checkpoint again(path), wpg::IoError);
    resumed.save([](std::ostream& os) { os << "state 2\n"; });
    std::filesystem::remove(dir.path / "run.ckpt.tmp");
    std::ofstream(dir.path / "run.ckpt.tmp") << "planted\n";
    EXPECT_NE(wpg::testing::error_message<wpg::IoError>([&] {
                resumed.save([](std::ostream& os) { os << "state 3\n"; });
              }).find("was removed or replaced by another program"),
              std::string::npos);
    EXPECT_EQ(read(dir.path / "run.ckpt.tmp"), "planted\n");
  }
  EXPECT_EQ(read(path), files_test_sealed("state 2\n"));
}
#endif

}  // namespace
