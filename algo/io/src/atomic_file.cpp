// Atomic file output: temporary file + fsync + rename, every return code checked.
#include "rgbdflow/io/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <streambuf>
#include <vector>

namespace rgbdflow::io {
namespace {

std::string errno_text(int err) { return std::strerror(err); }

/// Output stream buffer on a file descriptor that remembers the first errno.
class FdBuf final : public std::streambuf {
 public:
  explicit FdBuf(int fd) : fd_(fd), buf_(1 << 16) { setp(buf_.data(), buf_.data() + buf_.size()); }
  FdBuf(const FdBuf&) = delete;
  FdBuf& operator=(const FdBuf&) = delete;
  ~FdBuf() override = default;

  /// Writes `n` bytes unbuffered; false (errno kept) on failure.
  bool put(const char* p, std::size_t n) {
    while (n > 0) {
      const ssize_t w = ::write(fd_, p, n);
      if (w < 0) {
        if (errno == EINTR) continue;
        if (err_ == 0) err_ = errno;
        return false;
      }
      p += w;
      n -= static_cast<std::size_t>(w);
    }
    return true;
  }
  [[nodiscard]] int error() const { return err_; }

 protected:
  int_type overflow(int_type ch) override {
    if (!drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(ch, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(ch);
      pbump(1);
    }
    return traits_type::not_eof(ch);
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    if (n >= static_cast<std::streamsize>(buf_.size())) {
      if (!drain() || !put(s, static_cast<std::size_t>(n))) return 0;
      return n;
    }
    return std::streambuf::xsputn(s, n);
  }
  int sync() override { return drain() ? 0 : -1; }
  // Seeking (OpenVDB's seekable archive writes offsets back): flush, then lseek.
  pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode /*which*/) override {
    if (!drain()) return pos_type(off_type(-1));
    const int whence = dir == std::ios_base::beg ? SEEK_SET : dir == std::ios_base::cur ? SEEK_CUR : SEEK_END;
    const off_t p = ::lseek(fd_, static_cast<off_t>(off), whence);
    if (p < 0) {
      if (err_ == 0) err_ = errno;
      return pos_type(off_type(-1));
    }
    return pos_type(static_cast<off_type>(p));
  }
  pos_type seekpos(pos_type pos, std::ios_base::openmode which) override {
    return seekoff(off_type(pos), std::ios_base::beg, which);
  }

 private:
  bool drain() {
    const std::size_t n = static_cast<std::size_t>(pptr() - pbase());
    const bool ok = err_ == 0 && put(pbase(), n);
    setp(buf_.data(), buf_.data() + buf_.size());
    return ok;
  }
  int fd_;
  std::vector<char> buf_;
  int err_ = 0;
};

/// "<dir>/.<name>.tmp<pid>_<n><ext>": hidden, unique per process and call, same
/// directory (rename stays within one file system), same extension.
std::string temp_path_for(const std::filesystem::path& target) {
  static std::atomic<unsigned> counter{0};
  const std::filesystem::path name = target.filename();
  std::string tmp(".");
  tmp.append(name.stem().string());
  tmp.append(".tmp");
  tmp.append(std::to_string(::getpid()));
  tmp.push_back('_');
  tmp.append(std::to_string(counter.fetch_add(1)));
  tmp.append(name.extension().string());
  return (target.parent_path() / tmp).string();
}

void fsync_dir(const std::filesystem::path& dir) {
  // Makes the rename durable; failure here does not undo a complete file.
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

IoResult write_file_atomic(const std::string& path, const std::function<void(std::ostream&)>& write) {
  const std::filesystem::path target(path);
  if (target.filename().empty()) return IoResult::failure(where(path, 0, "not a file name"));
  std::error_code ec;
  if (!target.parent_path().empty()) std::filesystem::create_directories(target.parent_path(), ec);
  if (ec) return IoResult::failure(where(path, 0, "cannot create the directory: " + ec.message()));
  const std::string tmp = temp_path_for(target);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) return IoResult::failure(where(path, 0, "cannot open for writing: " + errno_text(errno)));

  std::string failure;
  {
    FdBuf buf(fd);
    std::ostream os(&buf);
    try {
      write(os);
      os.flush();
    } catch (const std::exception& e) {
      failure = std::string("write failed: ") + e.what();
    }
    if (failure.empty() && buf.error() != 0) failure = "write failed: " + errno_text(buf.error());
    if (failure.empty() && !os) failure = "write failed: the stream reported an error";
  }
  if (failure.empty() && ::fsync(fd) != 0) failure = "fsync failed: " + errno_text(errno);
  if (::close(fd) != 0 && failure.empty()) failure = "close failed: " + errno_text(errno);
  if (failure.empty() && ::rename(tmp.c_str(), path.c_str()) != 0)
    failure = "rename from " + tmp + " failed: " + errno_text(errno);
  if (!failure.empty()) {
    ::unlink(tmp.c_str());
    return IoResult::failure(where(path, 0, failure));
  }
  fsync_dir(target.parent_path());
  return {};
}

IoResult write_file_atomic(const std::string& path, std::string_view bytes) {
  return write_file_atomic(path, [bytes](std::ostream& os) {
    os.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  });
}

IoResult check_writable_dir(const std::string& dir) {
  std::error_code ec;
  const std::filesystem::path d(dir.empty() ? "." : dir);
  std::filesystem::create_directories(d, ec);
  if (ec) return IoResult::failure("output directory '" + dir + "': cannot create it: " + ec.message());
  if (!std::filesystem::is_directory(d, ec))
    return IoResult::failure("output directory '" + dir + "': not a directory");
  const std::string probe = temp_path_for(d / "write-test");
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) return IoResult::failure("output directory '" + dir + "': not writable: " + errno_text(errno));
  ::close(fd);
  ::unlink(probe.c_str());
  return {};
}

}  // namespace rgbdflow::io
