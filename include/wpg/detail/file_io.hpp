/// @file
/// @brief Reusable text buffers and safe, crash-safe file writes for the trial log, the
/// checkpoint and the tools' other outputs. Nothing here allocates once a buffer has reached its
/// working size.
///
/// Every output is created safely: a path that exists and is not a regular file (a directory, a
/// device, a FIFO, a socket, a symbolic link) is refused by name; a temporary file is created
/// exclusively and never through a link (O_EXCL | O_NOFOLLOW); a stale one is removed first,
/// never followed or truncated.
///
/// Portable C++ throughout, with one POSIX path for AtomicFile (exchange instead of rename,
/// fsync, an advisory lock) and AppendFile. This is the only header reachable from <wpg/wpg.hpp>
/// that may include a POSIX header, and only inside the WPG_DETAIL_POSIX_FILES block below
/// (checked by tests/test_portability.cpp). Define WPG_PORTABLE_FILES to build the standard-C++
/// path on a POSIX system too (the tests do, to keep it working). That path has no fsync and no
/// lock (standard C++ has neither): `durable` and `lock` are accepted and do nothing there.
#pragma once

#include <array>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <ostream>
#include <span>
#include <streambuf>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include <wpg/core/error.hpp>

#if !defined(WPG_PORTABLE_FILES) && (defined(__unix__) || defined(__APPLE__))
#define WPG_DETAIL_POSIX_FILES 1
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>
#endif

namespace wpg::detail {

/// A std::streambuf that appends to a std::string it owns. clear() keeps the capacity, so a
/// stream that is cleared and refilled every trial stops allocating after the first one.
class StringBuffer : public std::streambuf {
 public:
  const std::string& str() const noexcept { return m_text; }
  void clear() noexcept { m_text.clear(); }

 protected:
  int_type overflow(int_type ch) override {
    if (ch != traits_type::eof())
      m_text.push_back(static_cast<char>(ch));
    return ch;
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    m_text.append(s, static_cast<std::size_t>(n));
    return n;
  }

 private:
  std::string m_text;
};

/// An ostream over a StringBuffer.
class TextStream : public std::ostream {
 public:
  TextStream() : std::ostream(&m_buffer) {}
  const std::string& str() const noexcept { return m_buffer.str(); }
  void clear_text() noexcept { m_buffer.clear(); }

 private:
  StringBuffer m_buffer;
};

/// Throws IoError "<what> '<path>': <the reason errno gives>".
[[noreturn]] inline void fail_io(std::string_view what, const std::filesystem::path& path) {
  fail_errno(std::string(what) + " '" + path.string() + "'");
}

/// The 64-bit FNV-1a hash (offset basis 0xcbf29ce484222325, prime 0x100000001b3) of the bytes
/// passed to update(), in order: the checkpoint's checksum and its digest of the trial log.
class Fnv1a64 {
 public:
  void update(std::string_view bytes) noexcept {
    for (const char c : bytes)
      m_value = (m_value ^ static_cast<unsigned char>(c)) * 0x100000001b3ULL;
  }
  std::uint64_t value() const noexcept { return m_value; }

  /// The hash of `bytes`.
  static std::uint64_t of(std::string_view bytes) noexcept {
    Fnv1a64 hash;
    hash.update(bytes);
    return hash.value();
  }
  /// `value` as 16 lowercase hexadecimal digits, the form the checkpoint stores (an array, so
  /// that a checkpoint is written without allocating).
  static std::array<char, 16> hex(std::uint64_t value) noexcept {
    std::array<char, 16> text{};
    for (std::size_t i = text.size(); i-- > 0; value >>= 4)
      text[i] = "0123456789abcdef"[value & 0xf];
    return text;
  }

 private:
  std::uint64_t m_value = 0xcbf29ce484222325ULL;
};

/// The temporary file beside `path` through which it is replaced: `<path>.tmp`.
inline std::filesystem::path temporary_path(const std::filesystem::path& path) {
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  return tmp;
}

/// Throws IoError naming `path` (as "<what> '<path>'") if it exists and is not a regular file:
/// a directory, a device, a FIFO, a socket or a symbolic link (never followed), which an output
/// must not replace.
inline void require_regular_or_absent(const std::filesystem::path& path, std::string_view what) {
  namespace fs = std::filesystem;
  std::error_code error;
  const fs::file_type type = fs::symlink_status(path, error).type();
  const char* kind = nullptr;
  switch (type) {
    case fs::file_type::not_found:
    case fs::file_type::regular:
      return;
    case fs::file_type::directory:
      kind = "a directory";
      break;
    case fs::file_type::symlink:
      kind = "a symbolic link";
      break;
    case fs::file_type::block:
    case fs::file_type::character:
      kind = "a device";
      break;
    case fs::file_type::fifo:
      kind = "a FIFO";
      break;
    case fs::file_type::socket:
      kind = "a socket";
      break;
    default:
      if (error)
        throw IoError("cannot inspect " + std::string(what) + " '" + path.string() +
                      "': " + error.message());
      kind = "not a regular file";
  }
  throw IoError(std::string(what) + " '" + path.string() + "' is " + kind +
                ", not a regular file; it is not replaced: choose another path");
}

/// An output name and what it is, for require_distinct().
struct OutputName {
  std::string what;
  std::filesystem::path path;
};

/// Throws InvalidArgument naming both if two of `outputs` are the same file (compared after
/// making them absolute and resolving the links in their existing directories; a link at the
/// name itself is not followed, since it is refused or removed, never written through), so that
/// no output overwrites another. Call it before anything is written.
inline void require_distinct(std::span<const OutputName> outputs) {
  std::vector<std::filesystem::path> resolved;
  for (const OutputName& output : outputs) {
    const std::filesystem::path name = std::filesystem::absolute(output.path).lexically_normal();
    resolved.push_back(std::filesystem::weakly_canonical(name.parent_path()) / name.filename());
  }
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (resolved[i] == resolved[j]) {
        throw InvalidArgument(outputs[j].what + " '" + outputs[j].path.string() + "' and " +
                              outputs[i].what + " '" + outputs[i].path.string() +
                              "' are the same file; give each output its own path");
      }
    }
  }
}

/// Removes a stale temporary file `tmp` (a regular file a killed run left, or a link planted
/// there: the link itself, never what it points to), so that it can be created afresh with
/// O_EXCL. Throws IoError naming it if it is anything else (a directory, a device, ...).
inline void remove_stale_temporary(const std::filesystem::path& tmp, std::string_view what) {
  namespace fs = std::filesystem;
  std::error_code error;
  const fs::file_type type = fs::symlink_status(tmp, error).type();
  if (type == fs::file_type::not_found)
    return;
  if (type != fs::file_type::regular && type != fs::file_type::symlink)
    require_regular_or_absent(tmp, std::string(what) + "'s temporary file");
  if (!fs::remove(tmp, error) && error)
    throw IoError("cannot remove the stale temporary file '" + tmp.string() +
                  "': " + error.message());
}

/// Renames the file `tmp` that another program wrote (gnuplot) over `path`, atomically, after
/// checking that `tmp` is a regular file and `path` is a regular file or absent. Throws IoError.
inline void rename_written_temporary(const std::filesystem::path& tmp,
                                     const std::filesystem::path& path, std::string_view what) {
  require_regular_or_absent(path, what);
  if (std::filesystem::symlink_status(tmp).type() != std::filesystem::file_type::regular)
    require_regular_or_absent(tmp, std::string(what) + "'s temporary file");
  std::error_code error;
  std::filesystem::rename(tmp, path, error);
  if (error)
    throw IoError("cannot replace " + std::string(what) + " '" + path.string() +
                  "': " + error.message());
}

/// A file replaced atomically, as often as needed, through its temporary file `<path>.tmp`
/// (temporary_path()): a reader, or a run resumed after a kill, sees the previous version or
/// the new one, never a torn one. The path must be a regular file or absent
/// (require_regular_or_absent()). Not copyable.
///
/// POSIX: the temporary file is created once, with O_EXCL | O_NOFOLLOW (a stale one is removed
/// first, remove_stale_temporary()), kept open, and checked before every write to be still the
/// file at its name (fstat against lstat). It is rewritten in place (no truncation to zero) and
/// exchanged with `path` (renameat2 RENAME_EXCHANGE), so that afterwards it holds the previous
/// version and is the next one to write. Why not write-then-rename-over: on ext4 (auto_da_alloc)
/// renaming over an existing file, or truncating one to zero, forces the new data to disk, about
/// 0.5 ms per call. Where the exchange is unavailable (another POSIX system, an old kernel, a
/// file system without it) or `path` does not exist yet, a plain rename replaces it, which is as
/// atomic, and the next replace() creates a new temporary file.
///
/// `durable`: replace() returns only after the new file and its directory entry are on disk
/// (fsync of the file, then of the directory), so that a power loss keeps the new version or the
/// previous one. `lock`: an exclusive advisory lock (flock, non-blocking) on `path` and its
/// temporary file for the object's life; a second AtomicFile on the same path, in this process
/// or another, is refused at once with IoError. The lock is taken when `path` exists at
/// construction, and otherwise at the first replace().
///
/// Portable path (WPG_PORTABLE_FILES or a non-POSIX system): the temporary file is written with
/// std::fopen "wbx" (exclusive) and renamed over `path`; no fsync and no lock.
class AtomicFile {
 public:
  /// `what` names the file in messages ("checkpoint"). Throws IoError if `path` is not a regular
  /// file, or, with `lock`, if another AtomicFile holds its lock.
  AtomicFile(std::filesystem::path path, std::string what, bool durable, bool lock)
      : m_path(std::move(path)),
        m_tmp(temporary_path(m_path)),
        m_what(std::move(what)),
        m_durable(durable),
        m_lock(lock) {
    require_regular_or_absent(m_path, m_what);
#ifdef WPG_DETAIL_POSIX_FILES
    m_target = ::open(m_path.c_str(), O_WRONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
    if (m_target < 0 && errno != ENOENT)
      fail_io("cannot open " + m_what, m_path);
    if (m_target >= 0)
      lock_or_refuse(m_target);
#endif
  }
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile() {
#ifdef WPG_DETAIL_POSIX_FILES
    for (const int fd : {m_target, m_spare, m_dir}) {
      if (fd >= 0)
        (void)::close(fd);
    }
#endif
  }

  const std::filesystem::path& path() const noexcept {
    return m_path;
  }

  /// Replaces the file with `text`. Throws IoError naming the file on failure.
  void replace(std::string_view text) {
#ifdef WPG_DETAIL_POSIX_FILES
    if (m_spare < 0)
      m_spare = create_temporary();
    else
      check_temporary();
    bool written = true;
    for (std::string_view left = text; written && !left.empty();) {
      const ssize_t n = ::pwrite(m_spare, left.data(), left.size(),
                                 static_cast<off_t>(text.size() - left.size()));
      if (n < 0 && errno == EINTR)
        continue;
      written = n >= 0;
      if (written)
        left.remove_prefix(static_cast<std::size_t>(n));
    }
    written = written && ::ftruncate(m_spare, static_cast<off_t>(text.size())) == 0 &&
              (!m_durable || ::fsync(m_spare) == 0);
    if (!written)
      fail_io("cannot write", m_tmp);
    exchange();
    if (m_durable)
      sync_directory();
#else
    remove_stale_temporary(m_tmp, m_what);
    std::FILE* file = std::fopen(m_tmp.string().c_str(), "wbx");
    if (file == nullptr)
      fail_io("cannot create", m_tmp);
    const bool written = std::fwrite(text.data(), 1, text.size(), file) == text.size();
    if (std::fclose(file) != 0 || !written)
      fail_io("cannot write", m_tmp);
    std::error_code error;
    std::filesystem::rename(m_tmp, m_path, error);  // replaces `path` atomically
    if (error)
      throw IoError("cannot replace '" + m_path.string() + "': " + error.message());
#endif
  }

  /// Removes the temporary file (the previous version, after an exchange), for a file written
  /// once. Throws IoError if it cannot.
  void remove_temporary() {
#ifdef WPG_DETAIL_POSIX_FILES
    if (m_spare < 0)
      return;
    check_temporary();
    if (::unlink(m_tmp.c_str()) != 0)
      fail_io("cannot remove", m_tmp);
    (void)::close(std::exchange(m_spare, -1));
#endif
  }

 private:
#ifdef WPG_DETAIL_POSIX_FILES
  /// Takes the lock on `fd` (if `lock`), or throws IoError: another run holds it.
  void lock_or_refuse(int fd) const {
    if (!m_lock || ::flock(fd, LOCK_EX | LOCK_NB) == 0)
      return;
    if (errno == EWOULDBLOCK) {
      throw IoError(m_what + " '" + m_path.string() +
                    "' is in use by another run (it holds the file's lock); wait for that run to "
                    "end or stop it, or use another path");
    }
    fail_io("cannot lock " + m_what, m_path);
  }

  /// Creates the temporary file exclusively, without following a link, after removing a stale
  /// one that no other run holds.
  int create_temporary() const {
    const int stale = ::open(m_tmp.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
    if (stale >= 0) {
      struct stat info {};
      const bool regular = ::fstat(stale, &info) == 0 && S_ISREG(info.st_mode);
      try {
        if (regular)
          lock_or_refuse(stale);  // a live run's temporary file is not stale
      } catch (...) {
        (void)::close(stale);
        throw;
      }
      (void)::close(stale);
    }
    remove_stale_temporary(m_tmp, m_what);
    const int fd =
        ::open(m_tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd < 0)
      fail_io("cannot create", m_tmp);
    try {
      lock_or_refuse(fd);
    } catch (...) {
      (void)::close(fd);
      throw;
    }
    return fd;
  }

  /// Throws IoError unless the file at the temporary name is still the one this object holds.
  void check_temporary() const {
    struct stat held {
    }, named{};
    if (::fstat(m_spare, &held) != 0 || ::lstat(m_tmp.c_str(), &named) != 0 ||
        held.st_dev != named.st_dev || held.st_ino != named.st_ino) {
      throw IoError("the temporary file '" + m_tmp.string() + "' of " + m_what + " '" +
                    m_path.string() +
                    "' was removed or replaced by another program during the run; stop what "
                    "writes there, then resume");
    }
  }

  /// Puts the temporary file in the place of `path`: exchanged (the previous version becomes
  /// the temporary file) or, where that is unavailable or `path` is new, renamed.
  void exchange() {
#ifdef RENAME_EXCHANGE
    if (m_target >= 0) {
      if (::renameat2(AT_FDCWD, m_tmp.c_str(), AT_FDCWD, m_path.c_str(), RENAME_EXCHANGE) == 0) {
        std::swap(m_target, m_spare);
        return;
      }
      if (errno != EINVAL && errno != ENOSYS)
        fail_io("cannot replace", m_path);
    }
#endif
    if (std::rename(m_tmp.c_str(), m_path.c_str()) != 0)
      fail_io("cannot replace", m_path);
    if (m_target >= 0)
      (void)::close(m_target);
    m_target = std::exchange(m_spare, -1);
  }

  void sync_directory() {
    if (m_dir < 0) {
      const std::filesystem::path parent = std::filesystem::absolute(m_path).parent_path();
      m_dir = ::open(parent.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
      if (m_dir < 0)
        fail_io("cannot open the directory of", m_path);
    }
    if (::fsync(m_dir) != 0)
      fail_io("cannot sync the directory of", m_path);
  }
#endif

  std::filesystem::path m_path, m_tmp;
  std::string m_what;
  bool m_durable = false;
  bool m_lock = false;
#ifdef WPG_DETAIL_POSIX_FILES
  int m_target = -1;  ///< the file now at `path`, if known
  int m_spare = -1;   ///< the file now at the temporary name, the next to write
  int m_dir = -1;     ///< the directory, for fsync
#endif
};

/// Writes `text` to `path` atomically (AtomicFile) and removes the temporary file: for a file
/// written once. Throws IoError naming `what` and the path on failure.
inline void write_file_atomically(const std::filesystem::path& path, std::string_view what,
                                  std::string_view text, bool durable) {
  AtomicFile file(path, std::string(what), durable, false);
  file.replace(text);
  file.remove_temporary();
}

/// A file opened for appending; every append() reaches the operating system before it returns
/// (a process killed afterwards loses nothing of it) and, if `durable`, the disk (fsync; POSIX
/// only). Movable, not copyable.
class AppendFile {
 public:
  AppendFile() = default;
  /// Opens `path`, which must be an existing regular file (a link is not followed); throws
  /// IoError naming it on failure.
  AppendFile(const std::filesystem::path& path, bool durable) : m_durable(durable) {
#ifdef WPG_DETAIL_POSIX_FILES
    m_fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
    struct stat info {};
    if (m_fd < 0 || ::fstat(m_fd, &info) != 0 || !S_ISREG(info.st_mode))
      fail_io("cannot open", path);
#else
    require_regular_or_absent(path, "trial log");
    m_file = std::fopen(path.string().c_str(), "ab");
    if (m_file == nullptr)
      fail_io("cannot open", path);
#endif
  }
  AppendFile(AppendFile&& other) noexcept {
    swap(other);
  }
  AppendFile& operator=(AppendFile&& other) noexcept {
    swap(other);
    return *this;
  }
  AppendFile(const AppendFile&) = delete;
  AppendFile& operator=(const AppendFile&) = delete;
  ~AppendFile() {
#ifdef WPG_DETAIL_POSIX_FILES
    if (m_fd >= 0)
      (void)::close(m_fd);
#else
    if (m_file != nullptr)
      (void)std::fclose(m_file);
#endif
  }

  bool is_open() const noexcept {
#ifdef WPG_DETAIL_POSIX_FILES
    return m_fd >= 0;
#else
    return m_file != nullptr;
#endif
  }

  /// Appends `text` and flushes it (and syncs it if `durable`). False on error (errno set).
  bool append(std::string_view text) noexcept {
#ifdef WPG_DETAIL_POSIX_FILES
    while (!text.empty()) {
      const ssize_t n = ::write(m_fd, text.data(), text.size());
      if (n < 0 && errno == EINTR)
        continue;
      if (n < 0)
        return false;
      text.remove_prefix(static_cast<std::size_t>(n));
    }
    return !m_durable || ::fsync(m_fd) == 0;
#else
    return std::fwrite(text.data(), 1, text.size(), m_file) == text.size() &&
           std::fflush(m_file) == 0;
#endif
  }

 private:
  void swap(AppendFile& other) noexcept {
#ifdef WPG_DETAIL_POSIX_FILES
    std::swap(m_fd, other.m_fd);
#else
    std::swap(m_file, other.m_file);
#endif
    std::swap(m_durable, other.m_durable);
  }

#ifdef WPG_DETAIL_POSIX_FILES
  int m_fd = -1;
#else
  std::FILE* m_file = nullptr;
#endif
  bool m_durable = false;
};

}  // namespace wpg::detail
