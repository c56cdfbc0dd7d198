/// @file
/// @brief Reusable text buffers and crash-safe file writes for the learning loop's log and
/// checkpoint. POSIX only; nothing here allocates once a buffer has reached its working size.
#pragma once

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <ostream>
#include <streambuf>
#include <string>
#include <string_view>
#include <sys/stat.h>
#include <unistd.h>

#include <wpg/core/error.hpp>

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

/// Writes all of `text` to `fd`, retrying short writes. Returns false on error (errno set).
inline bool write_all(int fd, std::string_view text) noexcept {
  while (!text.empty()) {
    const ssize_t n = ::write(fd, text.data(), text.size());
    if (n < 0) {
      if (errno == EINTR)
        continue;
      return false;
    }
    text.remove_prefix(static_cast<std::size_t>(n));
  }
  return true;
}

/// Replaces the file at `path` with `text` atomically: the text goes to `tmp_path` first, which
/// is then swapped with `path`, so a reader (or a resumed run) sees the old file or the new one,
/// never a torn one. Afterwards `tmp_path` holds the previous version.
///
/// Why not write-then-rename-over: on ext4 (auto_da_alloc) renaming over an existing file, or
/// truncating one to zero, forces the new data to disk, about 0.5 ms per call, which would
/// dominate a trial. Rewriting `tmp_path` in place and exchanging the two names
/// (renameat2 RENAME_EXCHANGE) unlinks nothing and truncates nothing to zero. Where the
/// exchange is unavailable, or `path` does not exist yet, a plain rename is used.
/// Throws IoError naming the file on failure.
inline void write_file_atomically(const std::filesystem::path& path,
                                  const std::filesystem::path& tmp_path, std::string_view text) {
  const int fd = ::open(tmp_path.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0)
    fail_io("cannot create", tmp_path);
  const bool written = write_all(fd, text) && ::ftruncate(fd, static_cast<off_t>(text.size())) == 0;
  if (::close(fd) != 0 || !written)
    fail_io("cannot write", tmp_path);
  if (::renameat2(AT_FDCWD, tmp_path.c_str(), AT_FDCWD, path.c_str(), RENAME_EXCHANGE) == 0) {
    return;
  }
  if (errno != ENOENT && errno != EINVAL && errno != ENOSYS)
    fail_io("cannot replace", path);
  if (::rename(tmp_path.c_str(), path.c_str()) != 0)
    fail_io("cannot replace", path);
}

}  // namespace wpg::detail
