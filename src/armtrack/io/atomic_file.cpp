#include "armtrack/io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "armtrack/core/error.hpp"
#include "armtrack/core/output_file.hpp"

namespace armtrack::io {

AtomicFile::AtomicFile(std::filesystem::path path, std::ios::openmode mode)
    : path_(std::move(path)) {
  check_output_writable(path_);  // the rename would replace a device node, FIFO or folder
  tmp_ = path_;
  tmp_ += ".partial-" + std::to_string(::getpid());
  out_.open(tmp_, mode | std::ios::out | std::ios::trunc);
  if (!out_) {
    throw InputError(path_.string() + ": cannot create file: " + std::strerror(errno));
  }
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    std::error_code ec;
    std::filesystem::remove(tmp_, ec);
  }
}

void AtomicFile::commit() {
  out_.flush();
  if (!out_) throw InputError(path_.string() + ": write failed (disk full?)");
  out_.close();
  // fsync so that a crash right after the rename cannot leave an empty file behind the name.
  const int fd = ::open(tmp_.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
  std::error_code ec;
  std::filesystem::rename(tmp_, path_, ec);
  if (ec) throw InputError(path_.string() + ": cannot rename temporary file: " + ec.message());
  committed_ = true;
}

}  // namespace armtrack::io
