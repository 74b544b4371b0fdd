// A killed DDS subscriber: the subscribing graph (examples/split_fusion.yaml) is
// killed with SIGKILL mid-run; the publishing graph (split_capture.yaml, paced at
// 50 frames/s) must still finish normally with every frame emitted.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

extern char** environ;

namespace {

std::string source_dir() {
  const char* s = std::getenv("RGBDFLOW_SOURCE_DIR");
  return s ? s : RGBDFLOW_SOURCE_DIR_FALLBACK;
}

pid_t spawn(const std::vector<std::string>& args, const std::string& out_file) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  if (posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

/// Exit code, -1 on a signal death, -2 on timeout (the child is then killed).
int wait_exit(pid_t pid, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return -2;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(DdsFault, KilledSubscriberDoesNotStopThePublisher) {
  const std::string domain = std::to_string(100 + getpid() % 100);
  setenv("RGBDFLOW_DDS_DOMAIN", domain.c_str(), 1);
  const auto dir = std::filesystem::temp_directory_path() / ("rgbdflow_ddsfault_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string bin = RGBDFLOW_CLI, examples = source_dir() + "/examples/";
  const pid_t sub = spawn({bin, "run", "-q", examples + "split_fusion.yaml", "-o", dir.string()},
                          (dir / "sub.txt").string());
  ASSERT_GT(sub, 0);
  // 150 frames at 50 frames/s: 3 s of publishing; the subscriber dies after ~1 s of it.
  const pid_t pub = spawn({bin, "run", examples + "split_capture.yaml", "--set", "camera.frames=150", "--set",
                           "camera.rate_hz=50"},
                          (dir / "pub.txt").string());
  ASSERT_GT(pub, 0);
  // The publisher waits for its reader at load time; once it prints progress or a
  // second passes after discovery, kill the subscriber.
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  int status = 0;
  ASSERT_EQ(waitpid(sub, &status, WNOHANG), 0)
      << "the subscriber still runs: " << read_text((dir / "sub.txt").string());
  kill(sub, SIGKILL);
  waitpid(sub, &status, 0);
  const auto t_kill = std::chrono::steady_clock::now();
  const int rc = wait_exit(pub, 90);
  const std::string out = read_text((dir / "pub.txt").string());
  EXPECT_EQ(rc, 0) << out;
  // The publisher's summary: the camera emitted all 150 frames (frame + truth each).
  EXPECT_NE(out.find("graph 'split_capture' ran"), std::string::npos) << out;
  std::istringstream lines(out);
  std::string line;
  bool camera_seen = false;
  while (std::getline(lines, line)) {
    std::istringstream f(line);
    std::string name, type;
    std::uint64_t steps = 0, in = 0, emitted = 0;
    if (f >> name >> type >> steps >> in >> emitted && name == "camera") {
      camera_seen = true;
      EXPECT_EQ(emitted, 2u * 150u) << line;
    }
  }
  EXPECT_TRUE(camera_seen) << out;
  const double after_kill_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_kill).count();
  std::printf("publisher finished %.1f s after the subscriber was killed\n", after_kill_s);
  std::filesystem::remove_all(dir);
}

}  // namespace
