/// @file
/// @brief Checkpoint: the Learner's whole state as exact text, replaced atomically after every
/// trial, so that an interrupted run resumes with the same bits as one that never stopped.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <istream>
#include <ostream>
#include <sstream>
#include <string>
#include <utility>

#include <wpg/core/error.hpp>
#include <wpg/detail/file_io.hpp>
#include <wpg/detail/text_io.hpp>

namespace wpg {

/// A rig whose complete state can be written and restored (MockPlate): its state then goes into
/// the checkpoint, so a resumed simulated run repeats an uninterrupted one bit for bit. A real rig
/// has physical state that cannot be restored, and does not model this.
template <class R>
concept CheckpointableRig = requires(const R& rig, R& mutable_rig, std::ostream& os,
                                     std::istream& is) {
  rig.save(os);
  mutable_rig.load(is);
};

/// The checkpoint file: a format line `wpg.checkpoint <version>` followed by the state its owner
/// writes. save() replaces the file atomically (detail::write_file_atomically()): a reader sees
/// the previous checkpoint or the new one, never a torn one. Its buffer is reused, so saving
/// does not allocate once it has reached its working size.
class Checkpoint {
 public:
  /// The format version this wpg writes and reads; other versions are refused by name.
  static constexpr std::uint64_t kVersion = 2;

  /// A checkpoint at `path`; its temporary file is `<path>.tmp`.
  explicit Checkpoint(std::filesystem::path path)
      : m_path(std::move(path)), m_tmp(m_path.string() + ".tmp") {}
  Checkpoint(const Checkpoint&) = delete;
  Checkpoint& operator=(const Checkpoint&) = delete;

  const std::filesystem::path& path() const noexcept { return m_path; }

  /// Replaces the file with the format line and what `write_state(std::ostream&)` writes.
  /// Throws IoError naming the file if it cannot be written.
  template <class WriteState>
  void save(WriteState&& write_state) {
    m_text.clear_text();
    m_text << "wpg.checkpoint " << kVersion << '\n';
    write_state(static_cast<std::ostream&>(m_text));
    detail::write_file_atomically(m_path, m_tmp, m_text.str());
  }

  /// Reads the file, checks its format line, and passes the rest to
  /// `read_state(std::istream&, const std::string& where)`, where `where` names the file for
  /// messages. Throws IoError if it cannot be read, FormatError for another version.
  template <class ReadState>
  void load(ReadState&& read_state) const {
    std::ifstream file(m_path);
    if (!file)
      throw IoError("cannot read checkpoint '" + m_path.string() + "'");
    std::stringstream text;
    text << file.rdbuf();
    const std::string where = "checkpoint '" + m_path.string() + "'";
    if (const auto version = detail::read_count_field(text, "wpg.checkpoint");
        version != kVersion) {
      throw FormatError(where + " has format version " + std::to_string(version) +
                        ", but this wpg reads version " + std::to_string(kVersion) +
                        "; finish that run with the wpg that wrote it, or start a new run");
    }
    read_state(static_cast<std::istream&>(text), where);
  }

 private:
  std::filesystem::path m_path, m_tmp;
  detail::TextStream m_text;
};

}  // namespace wpg
