// Fault injection on the real `rgbdflow run` (child processes, real files): a full
// disk (RLIMIT_FSIZE in the child, SIGXFSZ ignored so writes fail with EFBIG), an
// unwritable --out, SIGINT at random points. Afterwards every output under its final
// name is complete (it parses) or absent, no temporary file is left, every failed
// sink is listed and the exit code says what happened.
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "rgbdflow/io/ply.hpp"
#include "rgbdflow/io/trajectory.hpp"
#include "rgbdflow/tsdf/tsdf_volume.hpp"

namespace fs = std::filesystem;

namespace {

/// A fresh directory, removed on destruction.
struct TempDir {
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "rgbdflow_fault_XXXXXX").string();
    path = ::mkdtemp(tmpl.data());
  }
  ~TempDir() {
    std::error_code ec;
    fs::permissions(path + "/ro", fs::perms::owner_all, ec);
    fs::remove_all(path, ec);
  }
  std::string path;
};

/// `rgbdflow run` in a child process; its stderr is collected through a pipe (a
/// pipe is not subject to RLIMIT_FSIZE). `fsize_limit` > 0 caps the size of any file
/// the child writes.
class CliRun {
 public:
  CliRun(const std::vector<std::string>& args, rlim_t fsize_limit = 0,
         const std::vector<std::string>& env = {}) {
    int fds[2];
    if (pipe(fds) != 0) return;
    pid_ = fork();
    if (pid_ == 0) {
      close(fds[0]);
      dup2(fds[1], 2);
      const int null = ::open("/dev/null", O_WRONLY);
      dup2(null, 1);
      for (const auto& e : env) putenv(const_cast<char*>(e.c_str()));
      if (fsize_limit > 0) {
        signal(SIGXFSZ, SIG_IGN);  // writes beyond the limit fail with EFBIG, as on a full disk
        rlimit rl{fsize_limit, fsize_limit};
        setrlimit(RLIMIT_FSIZE, &rl);
      }
      std::vector<char*> argv;
      static std::string bin = RGBDFLOW_CLI;
      argv.push_back(bin.data());
      for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      execv(bin.c_str(), argv.data());
      _exit(127);
    }
    close(fds[1]);
    reader_ = std::thread([this, fd = fds[0]] {
      char buf[4096];
      for (ssize_t n; (n = read(fd, buf, sizeof buf)) > 0;) err_.append(buf, static_cast<std::size_t>(n));
      close(fd);
    });
  }
  ~CliRun() {
    if (pid_ > 0 && !reaped_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    if (reader_.joinable()) reader_.join();
  }
  CliRun(const CliRun&) = delete;
  CliRun& operator=(const CliRun&) = delete;
  void signal_child(int sig) const { kill(pid_, sig); }
  /// Exit code; -1 on a signal death, -2 after `timeout_s`.
  int wait(double timeout_s = 120) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    int status = 0;
    while (waitpid(pid_, &status, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() > deadline) return -2;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    reaped_ = true;
    if (reader_.joinable()) reader_.join();
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  /// What the child wrote to stderr (complete after wait()).
  [[nodiscard]] const std::string& err() const { return err_; }

 private:
  pid_t pid_ = -1;
  bool reaped_ = false;
  std::thread reader_;
  std::string err_;
};

/// Five sinks' outputs: TUM trajectory, .vdb, two PLY meshes, a PNG preview. With
/// `started_file`, a test source creates that file once the graph runs.
std::string write_graph(const std::string& dir, int frames, const std::string& started_file = "") {
  const std::string path = dir + "/sinks.yaml";
  const std::string started = started_file.empty()
                                  ? std::string()
                                  : "  started:\n    type: test_count\n    params: { n: 1, started_file: \"" +
                                        started_file + "\" }\n";
  std::ofstream(path)
      << "graph: sinks\n"
         "nodes:\n"
      << started
      << "  camera:\n"
         "    type: synthetic_rgbd\n"
         "    params: { scene: room, frames: "
      << frames
      << ", width: 160, height: 120, color_width: 160, color_height: 120 }\n"
         "  gt:\n"
         "    type: gt_pose\n"
         "    inputs: { frame: camera.frame }\n"
         "  traj:\n"
         "    type: trajectory_writer\n"
         "    inputs: { pose: gt.pose }\n"
         "    params: { file: traj.txt }\n"
         "  fuse:\n"
         "    type: vdb_fusion\n"
         "    inputs: { frame: camera.frame }\n"
         "    params: { pose_source: ground_truth, voxel_m: 0.02, truncation_m: 0.08, preview_width: 160,\n"
         "              preview_height: 120 }\n"
         "  meshes:\n"
         "    type: ply_writer\n"
         "    inputs: { mesh: fuse.mesh }\n"
         "    params: { mesh_file: mesh_copy.ply }\n";
  return path;
}

const std::vector<std::string> kOutputs = {"traj.txt", "map.vdb", "mesh.ply", "mesh_copy.ply", "preview.png"};

/// Every file in `out` is one of kOutputs and parses completely; returns the names present.
std::vector<std::string> check_outputs(const std::string& out, std::size_t max_poses) {
  std::vector<std::string> present;
  for (const auto& e : fs::directory_iterator(out)) {
    const std::string name = e.path().filename().string();
    EXPECT_NE(std::find(kOutputs.begin(), kOutputs.end(), name), kOutputs.end())
        << "unexpected file (a temporary file left behind?): " << name;
    present.push_back(name);
    const std::string path = e.path().string();
    if (name == "traj.txt") {
      const auto t = rgbdflow::io::read_tum_trajectory(path);
      EXPECT_TRUE(t) << t.error;
      EXPECT_LE(t.poses.size(), max_poses);
    } else if (name == "map.vdb") {
      rgbdflow::vdb::IoResult r;
      const auto v = rgbdflow::vdb::TsdfVolume::load(path, &r);
      EXPECT_TRUE(v && r.ok) << path << ": " << r.error;
    } else if (name == "preview.png") {
      EXPECT_FALSE(cv::imread(path, cv::IMREAD_UNCHANGED).empty()) << path;
    } else if (name.ends_with(".ply")) {
      const auto m = rgbdflow::io::read_ply(path);
      EXPECT_TRUE(m) << path << ": " << m.error;
    }
  }
  std::sort(present.begin(), present.end());
  return present;
}

TEST(Fault, DiskFullLeavesNoTruncatedFileAndListsEveryFailedSink) {
  TempDir tmp;
  const std::string graph = write_graph(tmp.path, 40);
  const std::string out = tmp.path + "/out";
  // 16 KB: the trajectory (40 lines) fits, the map, the meshes and the preview do not.
  CliRun run({"run", "-q", graph, "--out", out}, 16 * 1024);
  EXPECT_EQ(run.wait(), 3);
  const std::string& err = run.err();
  const auto present = check_outputs(out, 40);
  EXPECT_EQ(present, std::vector<std::string>{"traj.txt"}) << err;
  EXPECT_EQ(rgbdflow::io::read_tum_trajectory(out + "/traj.txt").poses.size(), 40u);
  for (const char* name : {"map.vdb", "mesh.ply", "mesh_copy.ply"})
    EXPECT_NE(err.find(std::string(out) + "/" + name + ": write failed: File too large"), std::string::npos)
        << name << " not reported:\n"
        << err;
  EXPECT_NE(err.find("node 'fuse'"), std::string::npos) << err;
  EXPECT_NE(err.find("node 'meshes'"), std::string::npos) << err;
  EXPECT_NE(err.find("2 nodes failed"), std::string::npos) << err;

  // Nothing may be written at all: every sink fails, and every one is listed.
  const std::string out0 = tmp.path + "/out0";
  CliRun none({"run", "-q", graph, "--out", out0}, 1);
  EXPECT_EQ(none.wait(), 3);
  const std::string& err0 = none.err();
  EXPECT_TRUE(check_outputs(out0, 40).empty());
  for (const char* node : {"node 'fuse'", "node 'meshes'", "node 'traj'"})
    EXPECT_NE(err0.find(node), std::string::npos) << node << ":\n" << err0;
  EXPECT_NE(err0.find("3 nodes failed"), std::string::npos) << err0;
}

TEST(Fault, UnwritableOutIsReportedBeforeTheFirstFrame) {
  TempDir tmp;
  const std::string graph = write_graph(tmp.path, 40);
  // Under a regular file: no directory can be created there (also as root).
  std::ofstream(tmp.path + "/plain") << "x";
  CliRun under_file({"run", "-q", graph, "--out", tmp.path + "/plain/out"});
  EXPECT_EQ(under_file.wait(), 2);
  EXPECT_NE(under_file.err().find("output directory '" + tmp.path + "/plain/out': cannot create it"),
            std::string::npos)
      << under_file.err();
  EXPECT_EQ(under_file.err().find("node '"), std::string::npos) << "no node ran:\n" << under_file.err();
  if (geteuid() == 0) GTEST_SKIP() << "root writes into read-only directories";
  const std::string ro = tmp.path + "/ro";
  fs::create_directories(ro);
  fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
  CliRun run({"run", "-q", graph, "--out", ro});
  EXPECT_EQ(run.wait(), 2);
  EXPECT_NE(run.err().find("output directory '" + ro + "': not writable: Permission denied"),
            std::string::npos)
      << run.err();
}

TEST(Fault, SigintAtRandomPointsLeavesEveryOutputCompleteOrAbsent) {
  TempDir tmp;
  const int frames = 3000;  // longer than any delay below: the signal arrives mid-run
  const std::string started = tmp.path + "/started";
  const std::string graph = write_graph(tmp.path, frames, started);
  const std::vector<std::string> env = {"RGBDFLOW_PLUGIN_PATH=" RGBDFLOW_TEST_PLUGIN_DIR};
  std::mt19937 rng(static_cast<unsigned>(std::random_device{}()));
  std::uniform_int_distribution<int> delay_ms(0, 2000);
  int interrupted = 0;
  const int runs = 6;
  for (int i = 0; i < runs; ++i) {
    const std::string out = tmp.path + "/out" + std::to_string(i);
    const int d = delay_ms(rng);
    SCOPED_TRACE("run " + std::to_string(i) + ", SIGINT after " + std::to_string(d) + " ms");
    fs::remove(started);
    CliRun run({"run", "-q", graph, "--out", out}, 0, env);
    // The delay counts from the first step of the graph (plugins loaded, handlers
    // installed): a random point of the run, not of the start-up.
    const auto t0 = std::chrono::steady_clock::now();
    while (!fs::exists(started) && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    std::this_thread::sleep_for(std::chrono::milliseconds(d));
    run.signal_child(SIGINT);
    const int rc = run.wait();
    const std::vector<std::string> present =
        fs::exists(out) ? check_outputs(out, static_cast<std::size_t>(frames)) : std::vector<std::string>{};
    // 4: stopped, sinks flushed; 0: finished before the signal.
    EXPECT_TRUE(rc == 4 || rc == 0) << "exit " << rc << ": " << run.err();
    if (rc == 4) {
      ++interrupted;
      EXPECT_EQ(present,
                (std::vector<std::string>{"map.vdb", "mesh.ply", "mesh_copy.ply", "preview.png", "traj.txt"}))
          << "every sink flushes on SIGINT";
    }
  }
  EXPECT_GE(interrupted, runs / 2) << "most signals arrive while the graph runs";
}

}  // namespace
