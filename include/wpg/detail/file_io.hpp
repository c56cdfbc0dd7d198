/// @file
/// @brief Reusable text buffers and crash-safe file writes for the trial log and the checkpoint.
/// Nothing here allocates once a buffer has reached its working size.
///
/// Portable C++ throughout, with one POSIX fast path for the atomic replace (see
/// write_file_atomically()). This is the only header reachable from <wpg/wpg.hpp> that may
/// include a POSIX header, and only inside the WPG_DETAIL_POSIX_FILES block below (checked by
/// tests/test_portability.cpp). Define WPG_PORTABLE_FILES to build the standard-C++ path on a
/// POSIX system too (the tests do, to keep it working).
#pragma once

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <ostream>
#include <streambuf>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

#include <wpg/core/error.hpp>

#if !defined(WPG_PORTABLE_FILES) && (defined(__unix__) || defined(__APPLE__))
#define WPG_DETAIL_POSIX_FILES 1
#include <fcntl.h>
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

/// A file opened for appending; every append() reaches the operating system before it returns
/// (a process killed afterwards loses nothing of it). Movable, not copyable.
class AppendFile {
 public:
  AppendFile() = default;
  /// Opens `path`, which must exist; throws IoError naming it on failure.
  explicit AppendFile(const std::filesystem::path& path)
      : m_file(std::fopen(path.string().c_str(), "ab")) {
    if (m_file == nullptr)
      fail_io("cannot open", path);
  }
  AppendFile(AppendFile&& other) noexcept : m_file(std::exchange(other.m_file, nullptr)) {}
  AppendFile& operator=(AppendFile&& other) noexcept {
    std::swap(m_file, other.m_file);
    return *this;
  }
  AppendFile(const AppendFile&) = delete;
  AppendFile& operator=(const AppendFile&) = delete;
  ~AppendFile() {
    if (m_file != nullptr)
      (void)std::fclose(m_file);
  }

  bool is_open() const noexcept { return m_file != nullptr; }

  /// Appends `text` and flushes it. False on error (errno set).
  bool append(std::string_view text) noexcept {
    return std::fwrite(text.data(), 1, text.size(), m_file) == text.size() &&
           std::fflush(m_file) == 0;
  }

 private:
  std::FILE* m_file = nullptr;
};

/// Replaces the file at `path` with `text` atomically: the text goes to `tmp_path` first, which
/// then takes the place of `path`, so a reader (or a resumed run) sees the old file or the new
/// one, never a torn one. Throws IoError naming the file on failure.
///
/// On Linux, `tmp_path` is rewritten in place (no truncation to zero) and the two names are
/// exchanged (renameat2 RENAME_EXCHANGE), so that afterwards `tmp_path` holds the previous
/// version. Why not write-then-rename-over: on ext4 (auto_da_alloc) renaming over an existing
/// file, or truncating one to zero, forces the new data to disk, about 0.5 ms per call, which
/// would dominate a trial. Where the exchange is unavailable (another POSIX system, an old
/// kernel, a file system without it) or `path` does not exist yet, a plain rename replaces it,
/// which is as atomic.
inline void write_file_atomically(const std::filesystem::path& path,
                                  const std::filesystem::path& tmp_path, std::string_view text) {
#ifdef WPG_DETAIL_POSIX_FILES
  const int fd = ::open(tmp_path.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0)
    fail_io("cannot create", tmp_path);
  bool written = true;
  for (std::string_view left = text; written && !left.empty();) {
    const ssize_t n = ::write(fd, left.data(), left.size());
    if (n < 0 && errno == EINTR)
      continue;
    written = n >= 0;
    if (written)
      left.remove_prefix(static_cast<std::size_t>(n));
  }
  written = written && ::ftruncate(fd, static_cast<off_t>(text.size())) == 0;
  if (::close(fd) != 0 || !written)
    fail_io("cannot write", tmp_path);
#ifdef RENAME_EXCHANGE
  if (::renameat2(AT_FDCWD, tmp_path.c_str(), AT_FDCWD, path.c_str(), RENAME_EXCHANGE) == 0)
    return;
  if (errno != ENOENT && errno != EINVAL && errno != ENOSYS)
    fail_io("cannot replace", path);
#endif
  if (std::rename(tmp_path.c_str(), path.c_str()) != 0)
    fail_io("cannot replace", path);
#else
  std::FILE* file = std::fopen(tmp_path.string().c_str(), "wb");
  if (file == nullptr)
    fail_io("cannot create", tmp_path);
  const bool written = std::fwrite(text.data(), 1, text.size(), file) == text.size();
  if (std::fclose(file) != 0 || !written)
    fail_io("cannot write", tmp_path);
  std::error_code error;
  std::filesystem::rename(tmp_path, path, error);  // replaces `path` atomically
  if (error)
    throw IoError("cannot replace '" + path.string() + "': " + error.message());
#endif
}

}  // namespace wpg::detail
