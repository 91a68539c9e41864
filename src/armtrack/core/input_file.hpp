// Chunked reading of an input (regular file, FIFO, character device, /dev/stdin) in bounded
// memory: a maximum line length and input size, and the stop request (SIGINT/SIGTERM) checked
// between chunks and while a FIFO waits for its writer. See docs/design.md, 'Input limits'.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace armtrack {

/// Longest line a text input may have, bytes (a CSV row, a JSON line).
inline constexpr std::size_t kMaxLineBytes = std::size_t{1} << 20;
/// Largest table input (CSV), bytes.
inline constexpr std::uint64_t kMaxTableInputBytes = std::uint64_t{8} << 30;
/// Largest whole-text input (JSON configs, plans, profiles), bytes.
inline constexpr std::uint64_t kMaxTextInputBytes = std::uint64_t{64} << 20;

class InputFile {
 public:
  /// Opens `path` for reading without blocking (a FIFO's writer is awaited in read()); throws
  /// InputError "PATH: <open_error>" when it cannot be opened, and when a regular file is
  /// larger than `max_bytes`.
  InputFile(const std::filesystem::path& path, std::uint64_t max_bytes,
            const std::string& open_error = "cannot open file");
  ~InputFile();
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  /// Up to out.size() bytes, 0 at the end. Throws InputError on a read error or past
  /// `max_bytes`, Interrupted on the stop request.
  std::size_t read(std::span<char> out);
  /// The next line without its '\n'; false at the end. Throws InputError "PATH:LINE: line
  /// longer than …" past kMaxLineBytes, and what read() throws.
  bool getline(std::string& line);
  /// Lines returned by getline() so far (the 1-based number of the latest).
  std::size_t line_number() const { return line_number_; }
  /// Bytes returned so far (by read() or as lines, with their '\n').
  std::uint64_t bytes_consumed() const { return consumed_; }
  /// Size of a regular file, 0 for a stream.
  std::uint64_t size() const { return size_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::size_t read_raw(char* out, std::size_t n);
  bool fill();

  std::filesystem::path path_;
  std::uint64_t max_bytes_;
  int fd_ = -1;
  bool regular_ = false;
  std::uint64_t size_ = 0;
  std::uint64_t total_read_ = 0;
  std::uint64_t consumed_ = 0;
  std::size_t line_number_ = 0;
  std::vector<char> buf_;
  std::size_t begin_ = 0, end_ = 0;
  bool eof_ = false;
};

/// The whole input as a string (at most `max_bytes`), read with InputFile.
std::string read_input_text(const std::filesystem::path& path, std::uint64_t max_bytes,
                            const std::string& open_error = "cannot open file");

/// Human text for a byte count ("1 MiB", "64 MiB", "8 GiB", "123 bytes").
std::string byte_count_text(std::uint64_t bytes);

}  // namespace armtrack
