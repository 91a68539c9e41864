#include "armtrack/core/input_file.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "armtrack/core/error.hpp"
#include "armtrack/core/interrupt.hpp"

namespace armtrack {
namespace {
constexpr std::size_t kChunk = 64 * 1024;
}  // namespace

std::string byte_count_text(std::uint64_t bytes) {
  if (bytes >= (std::uint64_t{1} << 30) && bytes % (std::uint64_t{1} << 30) == 0)
    return std::to_string(bytes >> 30) + " GiB";
  if (bytes >= (std::uint64_t{1} << 20) && bytes % (std::uint64_t{1} << 20) == 0)
    return std::to_string(bytes >> 20) + " MiB";
  return std::to_string(bytes) + " bytes";
}

InputFile::InputFile(const std::filesystem::path& path, std::uint64_t max_bytes,
                     const std::string& open_error)
    : path_(path), max_bytes_(max_bytes) {
  // O_NONBLOCK: opening a FIFO without a writer must not block (read() waits, interruptibly).
  fd_ = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) throw InputError(path.string() + ": " + open_error);
  struct stat st {};
  if (::fstat(fd_, &st) != 0) {
    ::close(fd_);
    throw InputError(path.string() + ": " + open_error);
  }
  if (S_ISDIR(st.st_mode)) {
    ::close(fd_);
    throw InputError(path.string() + ": is a directory, not a file");
  }
  regular_ = S_ISREG(st.st_mode);
  if (regular_) {
    size_ = static_cast<std::uint64_t>(st.st_size);
    ::fcntl(fd_, F_SETFL, ::fcntl(fd_, F_GETFL) & ~O_NONBLOCK);
    if (size_ > max_bytes_) {
      ::close(fd_);
      throw InputError(path.string() + ": " + std::to_string(size_) +
                       " bytes, more than the limit of " + byte_count_text(max_bytes_) +
                       " for this input");
    }
  }
}

InputFile::~InputFile() {
  if (fd_ >= 0) ::close(fd_);
}

std::size_t InputFile::read_raw(char* out, std::size_t n) {
  for (;;) {
    throw_if_interrupted("reading " + path_.string());
    if (!regular_) {
      // A stream (FIFO, device): wait for data in short steps so the stop request is seen.
      pollfd p{fd_, POLLIN, 0};
      const int r = ::poll(&p, 1, 200);
      if (r == 0 || (r < 0 && errno == EINTR)) continue;
    }
    const ssize_t got = ::read(fd_, out, n);
    if (got < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      throw InputError(path_.string() + ": read error: " + std::strerror(errno));
    }
    total_read_ += static_cast<std::uint64_t>(got);
    if (total_read_ > max_bytes_) {
      throw InputError(path_.string() + ": more than the limit of " + byte_count_text(max_bytes_) +
                       " for this input");
    }
    return static_cast<std::size_t>(got);
  }
}

bool InputFile::fill() {
  if (eof_) return false;
  if (begin_ > 0) {
    std::memmove(buf_.data(), buf_.data() + begin_, end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
  }
  if (buf_.size() < end_ + kChunk) buf_.resize(end_ + kChunk);
  const std::size_t got = read_raw(buf_.data() + end_, kChunk);
  if (got == 0) {
    eof_ = true;
    return false;
  }
  end_ += got;
  return true;
}

std::size_t InputFile::read(std::span<char> out) {
  if (begin_ < end_) {
    const std::size_t n = std::min(out.size(), end_ - begin_);
    std::memcpy(out.data(), buf_.data() + begin_, n);
    begin_ += n;
    consumed_ += n;
    return n;
  }
  if (eof_ || out.empty()) return 0;
  const std::size_t n = read_raw(out.data(), out.size());
  if (n == 0) eof_ = true;
  consumed_ += n;
  return n;
}

bool InputFile::getline(std::string& line) {
  std::size_t scanned = begin_;
  for (;;) {
    // (memchr of an empty buffer's null data() is undefined even for 0 bytes: UBSan.)
    const void* nl = end_ > scanned ? std::memchr(buf_.data() + scanned, '\n', end_ - scanned)
                                    : nullptr;
    if (nl) {
      const auto pos = static_cast<std::size_t>(static_cast<const char*>(nl) - buf_.data());
      if (pos - begin_ > kMaxLineBytes) break;
      line.assign(buf_.data() + begin_, pos - begin_);
      consumed_ += pos + 1 - begin_;
      begin_ = pos + 1;
      ++line_number_;
      return true;
    }
    if (end_ - begin_ > kMaxLineBytes) break;
    scanned = end_ - begin_;  // relative: fill() moves the data to the front
    if (!fill()) {
      if (begin_ == end_) return false;
      line.assign(buf_.data() + begin_, end_ - begin_);  // the last line has no '\n'
      consumed_ += end_ - begin_;
      begin_ = end_;
      ++line_number_;
      return true;
    }
  }
  throw InputError(path_.string() + ":" + std::to_string(line_number_ + 1) +
                   ": line longer than " + byte_count_text(kMaxLineBytes) +
                   " (not a text file?)");
}

std::string read_input_text(const std::filesystem::path& path, std::uint64_t max_bytes,
                            const std::string& open_error) {
  InputFile in(path, max_bytes, open_error);
  std::string out;
  if (in.size() > 0) out.reserve(in.size());
  char buf[kChunk];
  for (;;) {
    const std::size_t n = in.read(buf);
    if (n == 0) break;
    out.append(buf, n);
  }
  return out;
}

}  // namespace armtrack
