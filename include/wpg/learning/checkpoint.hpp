/// @file
/// @brief Checkpoint: the Learner's whole state as exact text, replaced atomically after every
/// trial, so that an interrupted run resumes with the same bits as one that never stopped.
#pragma once

#include <charconv>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <istream>
#include <ostream>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

#include <wpg/core/error.hpp>
#include <wpg/detail/file_io.hpp>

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

/// The checkpoint file, format version 3:
///
///     wpg.checkpoint 3
///     <the state its owner writes>
///     checksum fnv1a64 <16 hex digits>
///     end
///
/// The checksum is the 64-bit FNV-1a hash (detail::Fnv1a64) of every byte before the checksum
/// line, the format line included. A file that is torn (cut at any length), has text after
/// `end`, or whose checksum does not match is refused by name. save() replaces the file
/// atomically (detail::AtomicFile), with fsync if `durable`, and the checkpoint holds an
/// advisory lock on its file for its life, so that a second run on the same file is refused at
/// once. Its buffer is reused, so saving does not allocate once it has reached its working
/// size.
class Checkpoint {
 public:
  /// The format version this wpg writes and reads; other versions are refused by name.
  static constexpr std::uint64_t kVersion = 3;

  /// A checkpoint at `path`; its temporary file is `<path>.tmp`, which after a save holds the
  /// previous checkpoint. `durable`: save() returns only once the file and its directory entry
  /// are on disk. Throws IoError if `path` exists and is not a regular file, or if another
  /// Checkpoint (in this process or another) holds its lock.
  explicit Checkpoint(std::filesystem::path path, bool durable = true)
      : m_file(std::move(path), "checkpoint", durable, true) {}
  Checkpoint(const Checkpoint&) = delete;
  Checkpoint& operator=(const Checkpoint&) = delete;

  const std::filesystem::path& path() const noexcept { return m_file.path(); }

  /// Replaces the file with the format line, what `write_state(std::ostream&)` writes, the
  /// checksum and the end marker. Throws IoError naming the file if it cannot be written.
  template <class WriteState>
  void save(WriteState&& write_state) {
    m_text.clear_text();
    m_text << kFormat << kVersion << '\n';
    write_state(static_cast<std::ostream&>(m_text));
    const std::uint64_t checksum = detail::Fnv1a64::of(m_text.str());
    const auto hex = detail::Fnv1a64::hex(checksum);
    m_text << kChecksum << std::string_view(hex.data(), hex.size()) << '\n' << kEnd;
    m_file.replace(m_text.str());
  }

  /// Reads the file, checks its format line, end marker and checksum, and passes the state to
  /// `read_state(std::istream&, const std::string& where)`, where `where` names the file for
  /// messages; the state must be read to its end. Throws IoError if it cannot be read,
  /// FormatError for another version, a torn or edited file, or state left unread.
  template <class ReadState>
  void load(ReadState&& read_state) const {
    const std::filesystem::path& path = m_file.path();
    std::ifstream file(path, std::ios::binary);
    if (!file)
      throw IoError("cannot read checkpoint '" + path.string() + "'");
    std::stringstream buffer;
    buffer << file.rdbuf();
    const std::string text = buffer.str();
    const std::string where = "checkpoint '" + path.string() + "'";
    const std::string format = std::string(kFormat) + std::to_string(kVersion) + "\n";
    if (const std::size_t newline = text.find('\n');
        text.rfind(kFormat, 0) == 0 && newline != std::string::npos) {
      const char* first = text.data() + kFormat.size();
      const char* last = text.data() + newline;
      std::uint64_t version = 0;
      const auto [end, error] = std::from_chars(first, last, version);
      if (error == std::errc{} && end == last && version != kVersion) {
        throw FormatError(where + " has format version " + std::to_string(version) +
                          ", but this wpg reads version " + std::to_string(kVersion) +
                          "; finish that run with the wpg that wrote it, or start a new run");
      }
    }
    const std::size_t sum = text.rfind(kChecksum);
    const std::size_t sum_end = sum + kChecksum.size() + 16;
    if (text.rfind(format, 0) != 0 || sum == std::string::npos || sum < format.size() ||
        text[sum - 1] != '\n' || sum_end + 1 + kEnd.size() != text.size() ||
        text.compare(sum_end, std::string::npos, "\n" + std::string(kEnd)) != 0 ||
        text.compare(sum + kChecksum.size(), 16, hex_of(std::string_view(text).substr(0, sum))) !=
            0) {
      throw FormatError("torn or edited " + where +
                        " (its end marker or checksum is missing or wrong); resume from a backup "
                        "or start a new run");
    }
    std::istringstream state(text.substr(format.size(), sum - format.size()));
    read_state(static_cast<std::istream&>(state), where);
    if (!(state >> std::ws).eof())
      throw FormatError(where + " holds more state than this run reads; it was not written for it");
  }

 private:
  static std::string hex_of(std::string_view bytes) {
    const auto hex = detail::Fnv1a64::hex(detail::Fnv1a64::of(bytes));
    return {hex.data(), hex.size()};
  }

  static constexpr std::string_view kFormat = "wpg.checkpoint ";
  static constexpr std::string_view kChecksum = "checksum fnv1a64 ";
  static constexpr std::string_view kEnd = "end\n";

  detail::AtomicFile m_file;
  detail::TextStream m_text;
};

}  // namespace wpg
