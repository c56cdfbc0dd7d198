/// @file
/// @brief TrialLog: the Learner's CSV trial log, one flushed row per trial, cut back to the
/// checkpoint on resume, and read back by the tools that plot it.
#pragma once

#include <algorithm>
#include <cassert>
#include <charconv>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <istream>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include <Eigen/Core>

#include <wpg/core/error.hpp>
#include <wpg/core/types.hpp>
#include <wpg/detail/file_io.hpp>
#include <wpg/detail/text_io.hpp>
#include <wpg/learning/trial.hpp>

namespace wpg {

/// The optional columns of a TrialLog (all off: the log of before they existed, byte for byte).
struct TrialLogColumns {
  /// period_s, amplitude_m after z1..zN: the period and amplitude each trial played (a policy
  /// that learns them, TimedStroke).
  bool timing = false;
  /// true_reward after detail (Learner::set_truth()).
  bool true_reward = false;
};

/// The trial log: a CSV file with the header
/// `trial,reward,baseline,w1..wN,z1..zN,status,<the reward's diagnostics>,detail`
/// (for a policy that learns its period and amplitude, with `period_s,amplitude_m`, the values
/// each trial played, after z1..zN) and one row per trial, each appended and flushed as the trial
/// ends. Numbers are written in the shortest text that parses back to the same double, so every
/// cell round-trips; commas and newlines in `detail` become semicolons. For the default
/// CostOfTransport reward the diagnostics are `energy_j,distance_m`.
///
/// Two optional parts, both absent by default (a log without them is byte for byte the log of
/// before they existed): an evaluation trial of the unperturbed w (LearnerParams::eval_every) is
/// a row whose status is `evaluation` when it was measured (its z is zero, its baseline NaN, and
/// its trial number the learning trial it follows), or the failure's status with a detail that
/// starts with `evaluation:`; and, with TrialLogColumns::true_reward, the header ends in a column
/// `true_reward` holding the true reward of w after the row (Learner::set_truth(), simulation
/// only).
///
/// The log keeps a digest of the bytes it holds (digest(): detail::Fnv1a64 of the header line and
/// the rows, newlines included), which the Learner's checkpoint stores, so that resume() can
/// refuse a log whose first rows are not the ones the checkpoint covers.
class TrialLog {
 public:
  /// One row read back by read().
  struct Row {
    std::uint64_t trial = 0;
    double reward = 0.0;
    double baseline = 0.0;
    Eigen::VectorXd w, z;
    /// NaN in a log without the timing columns.
    double period_s = std::numeric_limits<double>::quiet_NaN();
    double amplitude_m = std::numeric_limits<double>::quiet_NaN();
    std::string status;
    std::vector<double> diagnostics;
    std::string detail;
    /// NaN in a log without the `true_reward` column.
    double true_reward = std::numeric_limits<double>::quiet_NaN();
  };

  /// The status an evaluation row has when it was measured.
  static constexpr std::string_view kEvaluation = "evaluation";

  /// A log for a policy of `dimension` parameters and a reward with these diagnostics.
  /// `durable`: every row is on disk (fsync) before append() returns, and so is a new or
  /// cut-back file and its directory entry. `columns`: the optional columns it holds.
  TrialLog(Index dimension, std::span<const std::string_view> diagnostics, bool durable = true,
           TrialLogColumns columns = {})
      : m_header(header(dimension, diagnostics, columns)),
        m_diagnostics(diagnostics.size()),
        m_durable(durable),
        m_columns(columns) {}

  /// The header row (without its newline).
  static std::string header(Index dimension, std::span<const std::string_view> diagnostics,
                            TrialLogColumns columns = {}) {
    std::string text = "trial,reward,baseline";
    for (const char* prefix : {",w", ",z"}) {
      for (Index i = 1; i <= dimension; ++i)
        text.append(prefix).append(std::to_string(i));
    }
    if (columns.timing)
      text += ",period_s,amplitude_m";
    text += ",status";
    for (const std::string_view name : diagnostics)
      text.append(",").append(name);
    return text + (columns.true_reward ? ",detail,true_reward" : ",detail");
  }
  const std::string& header() const noexcept { return m_header; }

  bool is_open() const noexcept { return m_file.is_open(); }
  const std::filesystem::path& path() const noexcept { return m_path; }
  /// The digest of the file's bytes so far: its header line and the rows appended or kept.
  std::uint64_t digest() const noexcept { return m_digest.value(); }

  /// Starts a new log at `path` holding just the header. Throws IoError if a file is there
  /// already, unless `overwrite`, if it is not a regular file (even with `overwrite`:
  /// detail::require_regular_or_absent()), or if it cannot be written.
  void create(const std::filesystem::path& path, bool overwrite) {
    detail::require_regular_or_absent(path, "trial log");
    if (!overwrite && std::filesystem::exists(path)) {
      throw IoError("trial log '" + path.string() +
                    "' exists; resume that run, write the log elsewhere, or overwrite it");
    }
    replace(path, m_header + "\n");
  }

  /// Continues the log at `path` after `rows` trials: keeps its header and first `rows` complete
  /// rows and drops the rest (a run killed after its log row but before its checkpoint leaves a
  /// row too many, and perhaps a torn last line). `digest` is the checkpoint's digest() of the
  /// log it covers. Throws IoError if it cannot be read or written, FormatError, leaving the
  /// file as it was, if its header differs, it holds fewer rows, or the digest of its header
  /// and first `rows` rows is not `digest` (the log of another run, or an edited one).
  void resume(const std::filesystem::path& path, std::uint64_t rows, std::uint64_t digest) {
    detail::require_regular_or_absent(path, "trial log");
    std::ifstream in(path);
    if (!in) {
      throw IoError("cannot read trial log '" + path.string() +
                    "' to resume; it must be the log of the checkpointed run");
    }
    std::string line;
    if (!std::getline(in, line) || line != m_header) {
      throw FormatError("trial log '" + path.string() + "' does not start with the header '" +
                        m_header + "'; it is not the log of this run");
    }
    std::string kept = m_header + "\n";
    std::uint64_t complete = 0;
    while (complete < rows && std::getline(in, line) && !in.eof()) {
      kept += line + "\n";
      ++complete;
    }
    if (complete < rows) {
      throw FormatError("trial log '" + path.string() + "' holds " + std::to_string(complete) +
                        " complete rows but the checkpoint is at trial " + std::to_string(rows) +
                        "; they belong to different runs");
    }
    if (detail::Fnv1a64::of(kept) != digest) {
      throw FormatError("trial log '" + path.string() + "': its first " + std::to_string(rows) +
                        " rows are not the ones the checkpoint covers (their digest differs); "
                        "it is the log of another run or was edited. Resume with the run's own "
                        "log, or start a new run");
    }
    replace(path, kept);
  }

  /// Appends the row of `r` and flushes it. Throws IoError if it cannot be written.
  void append(const TrialResult& r) {
    assert(is_open() && "TrialLog::append before create() or resume()");
    assert(r.w.size() == r.z.size());
    auto& os = m_text;
    os.clear_text();
    os << r.trial << ',';
    detail::write_double(os, r.reward);
    os << ',';
    detail::write_double(os, r.baseline);
    for (const Eigen::VectorXd* v : {&r.w, &r.z}) {
      for (Index i = 0; i < v->size(); ++i) {
        os << ',';
        detail::write_double(os, (*v)(i));
      }
    }
    if (m_columns.timing) {
      for (const double x : {r.period_s, r.amplitude_m}) {
        os << ',';
        detail::write_double(os, x);
      }
    }
    os << ',' << (r.evaluation && r.status == TrialStatus::ok ? kEvaluation : to_string(r.status))
       << ',';
    for (std::size_t i = 0; i < m_diagnostics; ++i) {
      detail::write_double(os, r.diagnostics[i]);
      os << ',';
    }
    if (r.evaluation && r.status != TrialStatus::ok)
      os << kEvaluation << ": ";
    for (char c : r.detail)
      os.put(c == ',' || c == '\n' ? ';' : c);
    if (m_columns.true_reward) {
      os << ',';
      detail::write_double(os, r.true_reward);
    }
    os << '\n';
    if (!m_file.append(os.str()))
      detail::fail_io("cannot append to trial log", m_path);
    m_digest.update(os.str());
  }

  /// Reads a whole log back. Throws IoError if it cannot be read, FormatError naming the line
  /// and the cell if it is not a trial log.
  static std::vector<Row> read(const std::filesystem::path& path) {
    std::ifstream in(path);
    if (!in)
      throw IoError("cannot read trial log '" + path.string() + "'");
    return read(in, path.string());
  }

  /// Reads a whole log from `in`, as read(path) does from a file; messages call it `name`.
  static std::vector<Row> read(std::istream& in, const std::string& name) {
    std::string header_line, line;
    std::getline(in, header_line);
    const std::vector<std::string_view> names = split(header_line);  // views into header_line
    // Not names[k] == "w" + std::to_string(d): GCC 12 at -O3 takes that insert for an
    // out-of-bounds memcpy (-Wstringop-overflow, GCC PR 105329), an error with -Werror.
    const auto is_weight = [](std::string_view column, Index d) {
      return column.size() > 1 && column.front() == 'w' && column.substr(1) == std::to_string(d);
    };
    Index dimension = 0;
    while (3 + static_cast<std::size_t>(dimension) < names.size() &&
           is_weight(names[3 + static_cast<std::size_t>(dimension)], dimension + 1))
      ++dimension;
    const std::size_t timing_at = 3 + 2 * static_cast<std::size_t>(dimension);
    const TrialLogColumns columns{
        .timing = timing_at < names.size() && names[timing_at] == "period_s",
        .true_reward = !names.empty() && names.back() == "true_reward"};
    const std::size_t fixed =
        5 + 2 * static_cast<std::size_t>(dimension) + (columns.timing ? 2 : 0);
    const std::size_t tail = columns.true_reward ? 1 : 0;  // cells after detail
    // The header of `dimension` parameters, with the names between status and detail as the
    // reward's diagnostics, and nothing else.
    if (names.size() < fixed + tail ||
        header_line != header(dimension,
                              std::span(names).subspan(fixed - 1, names.size() - fixed - tail),
                              columns)) {
      throw FormatError("'" + name + "' does not start with a trial log header");
    }
    std::vector<Row> rows;
    for (std::size_t number = 2; std::getline(in, line); ++number) {
      const std::vector<std::string_view> cells = split(line);
      const auto where = [&](std::size_t cell) {
        return "trial log '" + name + "', line " + std::to_string(number) + ", " +
               std::string(names[std::min(cell, names.size() - 1)]);
      };
      if (cells.size() != names.size()) {
        throw FormatError(where(cells.size()) + ": expected " + std::to_string(names.size()) +
                          " cells, found " + std::to_string(cells.size()));
      }
      const auto number_at = [&](std::size_t cell) {
        double value = 0.0;
        const std::string_view text = cells[cell];
        const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
        if (error != std::errc{} || end != text.data() + text.size())
          throw FormatError(where(cell) + ": '" + std::string(text) + "' is not a number");
        return value;
      };
      Row& row = rows.emplace_back();
      const std::string_view trial = cells[0];
      const auto [trial_end, trial_error] =
          std::from_chars(trial.data(), trial.data() + trial.size(), row.trial);
      if (trial_error != std::errc{} || trial_end != trial.data() + trial.size())
        throw FormatError(where(0) + ": '" + std::string(trial) + "' is not a trial number");
      row.reward = number_at(1);
      row.baseline = number_at(2);
      row.w.resize(dimension);
      row.z.resize(dimension);
      for (Index i = 0; i < dimension; ++i) {
        row.w(i) = number_at(3 + static_cast<std::size_t>(i));
        row.z(i) = number_at(3 + static_cast<std::size_t>(dimension + i));
      }
      if (columns.timing) {
        row.period_s = number_at(timing_at);
        row.amplitude_m = number_at(timing_at + 1);
      }
      row.status = cells[fixed - 2];
      if (row.status != to_string(TrialStatus::ok) &&
          row.status != to_string(TrialStatus::rejected) &&
          row.status != to_string(TrialStatus::invalid_measurement) &&
          row.status != to_string(TrialStatus::rig_fault) && row.status != kEvaluation)
        throw FormatError(where(fixed - 2) + ": '" + row.status + "' is not a trial status");
      for (std::size_t i = fixed - 1; i + 1 + tail < cells.size(); ++i)
        row.diagnostics.push_back(number_at(i));
      row.detail = cells[cells.size() - 1 - tail];
      if (columns.true_reward)
        row.true_reward = number_at(cells.size() - 1);
    }
    return rows;
  }

 private:
  void replace(const std::filesystem::path& path, const std::string& text) {
    m_file = {};
    m_path = path;
    detail::write_file_atomically(path, "trial log", text, m_durable);
    m_file = detail::AppendFile(path, m_durable);
    m_digest = {};
    m_digest.update(text);
  }

  static std::vector<std::string_view> split(std::string_view line) {
    std::vector<std::string_view> cells;
    for (std::size_t start = 0;;) {
      const std::size_t comma = line.find(',', start);
      cells.push_back(line.substr(start, comma - start));
      if (comma == std::string_view::npos)
        return cells;
      start = comma + 1;
    }
  }

  std::string m_header;
  std::size_t m_diagnostics = 0;
  bool m_durable = true;
  TrialLogColumns m_columns;
  detail::Fnv1a64 m_digest;
  std::filesystem::path m_path;
  detail::AppendFile m_file;
  detail::TextStream m_text;
};

}  // namespace wpg
