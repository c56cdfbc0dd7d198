// libFuzzer target for the trial log reader, TrialLog::read(). A log it accepts is written out
// again cell by cell in the log's own format (the header line as read, then each row as
// TrialLog::append() writes it), and that text must read back to the same rows. See
// fuzz_loader.hpp for the property.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <istream>
#include <iterator>
#include <sstream>
#include <string>
#include <string_view>
#include <unistd.h>
#include <vector>

#include "fuzz_loader.hpp"
#include <wpg/wpg.hpp>

namespace {

/// A log as read: its header line and its rows.
struct Log {
  std::string header;
  std::vector<wpg::TrialLog::Row> rows;
};

void load_log(Log& log, std::istream& is) {
  std::vector<wpg::TrialLog::Row> rows = wpg::TrialLog::read(is, "input");
  is.clear();
  is.seekg(0);
  std::getline(is, log.header);
  log.rows = std::move(rows);
}

std::string save_log(const Log& log) {
  std::ostringstream os;
  os << log.header << '\n';
  for (const wpg::TrialLog::Row& row : log.rows) {
    os << row.trial << ',';
    wpg::detail::write_double(os, row.reward);
    os << ',';
    wpg::detail::write_double(os, row.baseline);
    for (const Eigen::VectorXd* v : {&row.w, &row.z}) {
      for (wpg::Index i = 0; i < v->size(); ++i) {
        os << ',';
        wpg::detail::write_double(os, (*v)(i));
      }
    }
    os << ',' << row.status << ',';
    for (double value : row.diagnostics) {
      wpg::detail::write_double(os, value);
      os << ',';
    }
    os << row.detail << '\n';
  }
  return os.str();
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  // The log of six trials of the stroke on MockPlate, one with a rejected stroke, cut after 0, 3
  // and 6 rows.
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("wpg-fuzz-trial-log-" + std::to_string(getpid()));
  wpg::MockPlate plate({.seed = 2});
  wpg::Learner learner(plate, wpg::SymmetricStroke(),
                       wpg::StrokeLearningParams{.radius_fraction = 1.5}.shell_optimizer(
                           wpg::SymmetricStroke::square()),
                       {.trials = 6, .seed = 3});
  learner.set_log(path, true);
  (void)learner.run();
  std::ifstream in(path, std::ios::binary);
  const std::string text(std::istreambuf_iterator<char>(in), {});
  std::filesystem::remove(path);
  std::vector<std::string> seeds;
  std::size_t end = 0;
  for (int row = 0; row <= 6; ++row) {
    end = text.find('\n', end) + 1;
    if (row % 3 == 0)
      seeds.push_back(text.substr(0, end));
  }
  fuzz_loader::write_seeds(*argc, *argv, seeds);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Log log;
  fuzz_loader::check_round_trip(log, std::string_view(reinterpret_cast<const char*>(data), size),
                                load_log, save_log);
  return 0;
}
