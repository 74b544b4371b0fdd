// Every `rgbdflow ...` command in the header comment of every examples/*.yaml works
// as written. A header line "#   rgbdflow <args>" is one command; a trailing
// "# ..." comment is dropped. Each runs through /bin/sh from a scratch directory that
// looks like the repository root (examples/ and ../shared/ are links), with:
//   - `rgbdflow` replaced by the built binary;
//   - `run` commands given `--set <source>.max_frames=N` for every synthetic_rgbd /
//     tum_rgbd source of the graph it runs (a value already given is lowered to N): a short
//     run that is the prefix of the documented one;
//   - absolute /tmp/ paths moved into the scratch directory;
//   - a DDS domain of its own ($RGBDFLOW_DDS_DOMAIN).
// Per file, `monitor` commands start first (they must exit by themselves at the end
// of stream), then the commands marked "# terminal N" together, then the others one
// after the other. Every command must exit 0. A graph reading kitchen-50 is skipped
// when the data is absent.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace fs = std::filesystem;

namespace {

constexpr int kFrames = 8;
/// Graphs that publish over DDS run long enough for the monitors to discover them
/// (a few seconds) even on a loaded machine.
constexpr int kPublishFrames = 90;
constexpr int kPublishRateHz = 15;
int g_frames = kFrames;
constexpr double kTimeoutS = 300;

fs::path source_dir() {
  const char* s = std::getenv("RGBDFLOW_SOURCE_DIR");
  return s ? s : RGBDFLOW_SOURCE_DIR_DEFAULT;
}

struct Command {
  std::string text;  ///< as written in the header (without its trailing comment)
  bool monitor = false;
  bool terminal = false;  ///< "# terminal N": runs alongside the others
};

std::vector<Command> header_commands(const fs::path& yaml) {
  std::vector<Command> out;
  std::ifstream in(yaml);
  static const std::regex cmd(R"(^#\s+(rgbdflow\s.*?)\s*$)");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind('#', 0) != 0) break;  // the header ends at the first YAML line
    std::smatch m;
    if (!std::regex_match(line, m, cmd)) continue;
    Command c;
    std::string text = m[1];
    if (const auto hash = text.find("  #"); hash != std::string::npos) {
      c.terminal = text.find("terminal", hash) != std::string::npos;
      text = text.substr(0, hash);
    }
    while (!text.empty() && text.back() == ' ') text.pop_back();
    c.text = text;
    c.monitor = text.rfind("rgbdflow monitor", 0) == 0;
    out.push_back(c);
  }
  return out;
}

std::vector<std::string> frame_sources(const fs::path& yaml) {
  std::vector<std::string> out;
  const YAML::Node g = YAML::LoadFile(yaml.string());
  for (const auto& n : g["nodes"]) {
    const std::string type = n.second["type"].as<std::string>("");
    if (type == "synthetic_rgbd" || type == "tum_rgbd") out.push_back(n.first.as<std::string>());
  }
  return out;
}

/// The graph file a `rgbdflow run GRAPH ...` command runs ("" for other commands).
std::string run_graph_of(const std::string& command) {
  static const std::regex run(R"(^rgbdflow\s+run\s+(\S+))");
  std::smatch m;
  return std::regex_search(command, m, run) ? std::string(m[1]) : std::string();
}

std::string rewrite(const Command& c, const fs::path& scratch) {
  std::string t = c.text;
  std::vector<std::string> sources;
  if (const std::string graph = run_graph_of(c.text); !graph.empty())
    sources = frame_sources(source_dir() / graph);  // examples/x.yaml, relative to the root
  t.replace(0, std::string("rgbdflow").size(), std::string("'") + RGBDFLOW_BIN + "'");
  t = std::regex_replace(t, std::regex(R"((^|\s)/tmp/)"), "$1" + (scratch / "tmp").string() + "/");
  if (t.find(" run ") != std::string::npos) {
    for (const auto& s : sources) {
      const std::regex given("--set " + s + R"(\.max_frames=(\d+))");
      std::smatch m;
      if (std::regex_search(t, m, given)) {
        const int n = std::min(std::stoi(m[1]), g_frames);
        t = std::regex_replace(t, given, "--set " + s + ".max_frames=" + std::to_string(n));
      } else {
        t += " --set " + s + ".max_frames=" + std::to_string(g_frames);
      }
      // A graph that publishes runs paced, so that it lives long enough (90 frames at
      // kPublishRateHz: 6 s) for a monitor to discover it on a loaded machine.
      if (g_frames == kPublishFrames && t.find(s + ".rate_hz=") == std::string::npos)
        t += " --set " + s + ".rate_hz=" + std::to_string(kPublishRateHz);
    }
    t += " --quiet";
  }
  return t;
}

/// One command through /bin/sh in `cwd`, output into `log`.
struct Process {
  pid_t pid = -1;
  std::string command;
  fs::path log;
  int status = -1;
  bool done = false;
};

Process start(const std::string& command, const fs::path& cwd, const fs::path& log) {
  Process p;
  p.command = command;
  p.log = log;
  p.pid = ::fork();
  if (p.pid == 0) {
    if (::chdir(cwd.c_str()) != 0) ::_exit(126);
    const std::string sh = command + " > '" + log.string() + "' 2>&1";
    ::execl("/bin/sh", "sh", "-c", sh.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return p;
}

bool wait(Process& p, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!p.done && std::chrono::steady_clock::now() < deadline) {
    int status = 0;
    if (::waitpid(p.pid, &status, WNOHANG) == p.pid) {
      p.done = true;
      p.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (!p.done) {
    ::kill(p.pid, SIGKILL);
    ::waitpid(p.pid, nullptr, 0);
    p.done = true;
  }
  return false;
}

std::string read(const fs::path& f) {
  std::ifstream in(f);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

class ExampleHeaders : public ::testing::TestWithParam<std::string> {};

TEST_P(ExampleHeaders, EveryCommandWorksAsWritten) {
  const fs::path yaml = source_dir() / "examples" / GetParam();
  const auto commands = header_commands(yaml);
  if (commands.empty()) GTEST_SKIP() << GetParam() << " documents no rgbdflow command";
  const std::string text = read(yaml);
  g_frames = text.find("publish:") != std::string::npos ? kPublishFrames : kFrames;
  if (text.find("kitchen-50") != std::string::npos) {
    const char* data = std::getenv("RGBDFLOW_TEST_DATA");
    if (data == nullptr || !fs::exists(fs::path(data) / "kitchen-50"))
      GTEST_SKIP() << "kitchen-50 not found (RGBDFLOW_TEST_DATA)";
  }
  // A scratch "repository root": examples/ and ../shared/ as links, one per file.
  const fs::path base = fs::temp_directory_path() /
                        ("rgbdflow_examples_" + std::to_string(::getpid()) + "_" + yaml.stem().string());
  fs::remove_all(base);
  const fs::path root = base / "repo";
  fs::create_directories(root / "tmp");
  fs::create_symlink(source_dir() / "examples", root / "examples");
  if (const char* data = std::getenv("RGBDFLOW_TEST_DATA"); data != nullptr && fs::exists(data))
    fs::create_symlink(fs::path(data).parent_path(), base / "shared");
  // The main job's output, which other headers compare against.
  if (GetParam() != "enhanced_rgbd_mapping.yaml" && text.find("out/trajectory.txt") != std::string::npos) {
    const fs::path main = source_dir() / "examples" / "enhanced_rgbd_mapping.yaml";
    Process p = start("'" + std::string(RGBDFLOW_BIN) + "' run '" + main.string() +
                          "' --out out/ --quiet --set camera.max_frames=" + std::to_string(kFrames),
                      root, base / "main.log");
    ASSERT_TRUE(wait(p, kTimeoutS) && p.status == 0) << read(base / "main.log");
  }
  const std::string domain =
      std::to_string(1 + (::getpid() + static_cast<int>(yaml.stem().string().size()) * 7) % 200);
  ::setenv("RGBDFLOW_DDS_DOMAIN", domain.c_str(), 1);

  std::vector<Process> background;
  int k = 0;
  auto log_of = [&] { return base / ("cmd" + std::to_string(k++) + ".log"); };
  for (const auto& c : commands)
    if (c.monitor) background.push_back(start(rewrite(c, base), root, log_of()));
  if (!background.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  for (const auto& c : commands) {
    if (c.monitor || !c.terminal) continue;
    background.push_back(start(rewrite(c, base), root, log_of()));
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  for (const auto& c : commands) {
    if (c.monitor || c.terminal) continue;
    Process p = start(rewrite(c, base), root, log_of());
    const bool finished = wait(p, kTimeoutS);
    EXPECT_TRUE(finished && p.status == 0) << c.text << "\n  ran as: " << p.command << "\n  exit " << p.status
                                           << (finished ? "" : " (timed out)") << "\n"
                                           << read(p.log);
  }
  for (auto& p : background) {
    const bool finished = wait(p, kTimeoutS);
    EXPECT_TRUE(finished && p.status == 0)
        << "ran as: " << p.command << "\n  exit " << p.status << (finished ? "" : " (timed out)") << "\n"
        << read(p.log);
  }
  if (!HasFailure()) fs::remove_all(base);
}

std::vector<std::string> example_files() {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(source_dir() / "examples"))
    if (e.path().extension() == ".yaml") out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

INSTANTIATE_TEST_SUITE_P(Examples, ExampleHeaders, ::testing::ValuesIn(example_files()),
                         [](const ::testing::TestParamInfo<std::string>& i) {
                           std::string n = fs::path(i.param).stem().string();
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

}  // namespace
