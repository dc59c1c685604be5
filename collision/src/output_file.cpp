#include <sca/collision/output_file.hpp>
#include <sca/collision/utf8.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

namespace sca::collision {

/// An ostream buffer over a file descriptor that keeps the first write error.
class AtomicOutput::Buf : public std::streambuf {
 public:
  explicit Buf(int fd) : fd_(fd), data_(1 << 13) { setp(data_.data(), data_.data() + data_.size()); }
  int fd() const { return fd_; }
  int error() const { return error_; }
  /// Writes out the buffer; false (error() set) on a failure.
  bool drain() {
    const char* p = pbase();
    std::size_t n = static_cast<std::size_t>(pptr() - pbase());
    while (n > 0 && error_ == 0) {
      const ssize_t w = ::write(fd_, p, n);
      if (w < 0) {
        if (errno == EINTR) continue;
        error_ = errno;
        break;
      }
      if (w == 0) {
        error_ = EIO;
        break;
      }
      p += w;
      n -= static_cast<std::size_t>(w);
    }
    setp(data_.data(), data_.data() + data_.size());
    return error_ == 0;
  }

 protected:
  int_type overflow(int_type c) override {
    if (!drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  int sync() override { return drain() ? 0 : -1; }

 private:
  int fd_;
  std::vector<char> data_;
  int error_ = 0;
};

namespace {

std::string failed(const std::string& path, int error) {
  return printable(path) + ": write failed: " + std::strerror(error);
}

}  // namespace

AtomicOutput::AtomicOutput(const std::string& path) : path_(path), out_(nullptr) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode) && !S_ISLNK(st.st_mode)) {
    if (S_ISDIR(st.st_mode)) throw WriteError(failed(path, EISDIR));
    // A device or FIFO named as the output (/dev/null, /dev/full, a pipe) is
    // written in place, never renamed over. O_NONBLOCK: a FIFO nobody reads
    // fails at once (ENXIO) instead of blocking.
    const int fd = ::open(path.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
    if (fd < 0) throw WriteError(failed(path, errno));
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
    buf_ = std::make_unique<Buf>(fd);
    out_.rdbuf(buf_.get());
    return;  // tmp_ stays empty: nothing to rename or remove
  }
  const std::size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
  const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  std::string tmpl = dir + "." + name + ".XXXXXX";
  const int fd = ::mkstemp(tmpl.data());  // O_CREAT | O_EXCL: a fresh file, never a planted name
  if (fd < 0) throw WriteError(failed(path, errno));
  // mkstemp creates 0600; give the file the mode a plain create would (0666 less the umask).
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(fd, 0666 & ~mask);
  ::fcntl(fd, F_SETFD, FD_CLOEXEC);
  tmp_ = tmpl;
  buf_ = std::make_unique<Buf>(fd);
  out_.rdbuf(buf_.get());
}

AtomicOutput::~AtomicOutput() {
  out_.rdbuf(nullptr);
  if (buf_) ::close(buf_->fd());
  if (!committed_ && !tmp_.empty()) ::unlink(tmp_.c_str());
}

void AtomicOutput::commit() {
  const int fd = buf_->fd();
  int error = 0;
  if (!buf_->drain()) error = buf_->error();
  if (error == 0 && !out_) error = EIO;
  if (error == 0 && !tmp_.empty() && ::fsync(fd) != 0 && errno != EINVAL) error = errno;  // EINVAL: no fsync here
  out_.rdbuf(nullptr);
  const int closed = ::close(fd);
  buf_.reset();
  if (error == 0 && closed != 0) error = errno;
  // rename replaces a symlink planted under the final name, never follows it.
  if (error == 0 && !tmp_.empty() && ::rename(tmp_.c_str(), path_.c_str()) != 0) error = errno;
  if (error != 0) {
    if (!tmp_.empty()) ::unlink(tmp_.c_str());
    tmp_.clear();
    throw WriteError(failed(path_, error));
  }
  committed_ = true;
}

void writeOutputFile(const std::string& path, const std::string& text) {
  AtomicOutput f(path);
  f.stream().write(text.data(), static_cast<std::streamsize>(text.size()));
  f.commit();
}

}  // namespace sca::collision
