// Atomic file output (io/atomic_file.hpp) on real files: replace, failure under
// RLIMIT_FSIZE in a child process (the disk-full case), seeking writers, unwritable
// directories.
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "io_test_util.hpp"
#include "rgbdflow/io/atomic_file.hpp"
#include "rgbdflow/io/ply.hpp"

namespace fs = std::filesystem;
using rgbdflow::io::IoResult;

namespace {

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Names in `dir` (hidden ones too): a failed write must leave no temporary file.
std::vector<std::string> listing(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

/// Runs `fn` in a child process whose files may not grow beyond `limit` bytes
/// (SIGXFSZ ignored, so writes fail with EFBIG as on a full disk); returns what the
/// child reported through a pipe: "ok" or the error text.
template <class Fn>
std::string in_child_with_file_limit(rlim_t limit, Fn fn) {
  int fds[2];
  if (pipe(fds) != 0) return "pipe failed";
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    signal(SIGXFSZ, SIG_IGN);
    rlimit rl{limit, limit};
    setrlimit(RLIMIT_FSIZE, &rl);
    const IoResult r = fn();
    const std::string msg = r ? "ok" : r.error;
    (void)!write(fds[1], msg.data(), msg.size());
    _exit(0);
  }
  close(fds[1]);
  std::string out;
  char buf[512];
  for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) > 0;) out.append(buf, static_cast<std::size_t>(n));
  close(fds[0]);
  waitpid(pid, nullptr, 0);
  return out;
}

TEST(AtomicFile, WritesAndReplacesLeavingNoTemporaryFile) {
  rgbdflow::test::TempDir tmp;
  const std::string path = tmp.file("sub/dir/out.txt");
  ASSERT_TRUE(rgbdflow::io::write_file_atomic(path, std::string_view("first\n")));
  EXPECT_EQ(read_all(path), "first\n");
  ASSERT_TRUE(rgbdflow::io::write_file_atomic(path, [](std::ostream& os) { os << "second " << 2 << '\n'; }));
  EXPECT_EQ(read_all(path), "second 2\n");
  EXPECT_EQ(listing(tmp.file("sub/dir")), std::vector<std::string>{"out.txt"});
  // Large writes bypass the buffer; every byte arrives.
  const std::string big(3 << 20, 'x');
  ASSERT_TRUE(rgbdflow::io::write_file_atomic(path, big));
  EXPECT_EQ(fs::file_size(path), big.size());
}

TEST(AtomicFile, SeekingWriterGetsItsOffsetsBack) {
  // OpenVDB's seekable archive writes a placeholder and seeks back to fill it in.
  rgbdflow::test::TempDir tmp;
  const std::string path = tmp.file("seek.bin");
  ASSERT_TRUE(rgbdflow::io::write_file_atomic(path, [](std::ostream& os) {
    os << "HEAD????" << std::string(100000, '.');
    const auto end = os.tellp();
    os.seekp(4);
    os << "1234";
    os.seekp(end);
    os << "TAIL";
  }));
  const std::string s = read_all(path);
  ASSERT_EQ(s.size(), 8u + 100000u + 4u);
  EXPECT_EQ(s.substr(0, 8), "HEAD1234");
  EXPECT_EQ(s.substr(s.size() - 4), "TAIL");
}

TEST(AtomicFile, DiskFullKeepsTheOldFileAndNamesPathAndErrno) {
  rgbdflow::test::TempDir tmp;
  const std::string path = tmp.file("map.bin");
  ASSERT_TRUE(rgbdflow::io::write_file_atomic(path, std::string_view("old complete file\n")));
  const std::string big(1 << 20, 'y');
  const std::string err = in_child_with_file_limit(
      64 * 1024, [&] { return rgbdflow::io::write_file_atomic(path, [&](std::ostream& os) { os << big; }); });
  EXPECT_NE(err.find(path), std::string::npos) << err;
  EXPECT_NE(err.find("File too large"), std::string::npos) << err;
  EXPECT_EQ(read_all(path), "old complete file\n") << "the final name keeps the previous complete file";
  EXPECT_EQ(listing(tmp.path()), std::vector<std::string>{"map.bin"})
      << "the partial temporary file is removed";

  // The same through a real writer: a PLY mesh larger than the limit is absent, not truncated.
  rgbdflow::TriangleMesh mesh;
  for (int i = 0; i < 20000; ++i) mesh.vertices.emplace_back(static_cast<float>(i), 0.f, 0.f);
  for (int i = 0; i + 2 < 20000; ++i) mesh.triangles.emplace_back(i, i + 1, i + 2);
  const std::string ply = tmp.file("mesh.ply");
  const std::string perr =
      in_child_with_file_limit(64 * 1024, [&] { return rgbdflow::io::write_ply(ply, mesh); });
  EXPECT_NE(perr.find("mesh.ply"), std::string::npos) << perr;
  EXPECT_FALSE(fs::exists(ply));
  EXPECT_EQ(listing(tmp.path()), std::vector<std::string>{"map.bin"});
  // Without the limit the same mesh writes and reads back whole.
  ASSERT_TRUE(rgbdflow::io::write_ply(ply, mesh));
  const auto back = rgbdflow::io::read_ply(ply);
  ASSERT_TRUE(back) << back.error;
  EXPECT_EQ(back.mesh.triangles.size(), mesh.triangles.size());
}

TEST(AtomicFile, ThrowingWriterRemovesThePartialFile) {
  rgbdflow::test::TempDir tmp;
  const IoResult r = rgbdflow::io::write_file_atomic(tmp.file("x.json"), [](std::ostream& os) {
    os << std::string(100000, '{');
    throw std::runtime_error("encoder gave up");
  });
  EXPECT_FALSE(r);
  EXPECT_NE(r.error.find("x.json"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("encoder gave up"), std::string::npos) << r.error;
  EXPECT_TRUE(listing(tmp.path()).empty());
}

TEST(AtomicFile, UnwritableDirectoryIsReportedWithItsName) {
  if (geteuid() == 0) GTEST_SKIP() << "root writes into read-only directories";
  rgbdflow::test::TempDir tmp;
  const std::string ro = tmp.file("ro");
  fs::create_directories(ro);
  chmod(ro.c_str(), 0555);
  const IoResult r = rgbdflow::io::check_writable_dir(ro);
  EXPECT_FALSE(r);
  EXPECT_NE(r.error.find(ro), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("Permission denied"), std::string::npos) << r.error;
  const IoResult w = rgbdflow::io::write_file_atomic(ro + "/a.txt", std::string_view("a"));
  EXPECT_FALSE(w);
  EXPECT_NE(w.error.find(ro + "/a.txt"), std::string::npos) << w.error;
  EXPECT_TRUE(rgbdflow::io::check_writable_dir(tmp.file("new/child")));
  EXPECT_TRUE(fs::is_directory(tmp.file("new/child")));
  rgbdflow::test::write_text(tmp.file("plain"), "x");
  EXPECT_FALSE(rgbdflow::io::check_writable_dir(tmp.file("plain")));
  chmod(ro.c_str(), 0755);
}

}  // namespace
