// SIFT's first octave on the main job's inputs: OpenCV 4.6 builds its scale space from
// the image doubled (first_octave -1); rgbdflow's native-resolution DoG detector
// (first_octave 0) starts at the input size. Per input and setting, from the same run,
// one thread, CLOCK_THREAD_CPUTIME_ID: keypoints per frame (and how many come from the
// doubled octave), CPU ms per frame of detection alone and of detection + OpenCV's
// descriptor, and the ratio to first_octave -1.
//
//   bench_sift_octave [--frames N] [--data DIR] [--contrast C] [--edge R] [--layers S]
// (--contrast / --edge / --layers: SiftOptions contrast_threshold, edge_threshold,
// n_octave_layers of both settings)
// Inputs: the main job's synthetic corridor (frames 0, 300/N, ...) and kitchen-300
// ($RGBDFLOW_TEST_DATA/kitchen-300 or ../shared/data/kitchen-300, or --data DIR, a
// TUM-layout folder), when present.
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "rgbdflow/features/dog.hpp"
#include "rgbdflow/features/sift.hpp"
#include "rgbdflow/synthetic/source.hpp"

namespace fs = std::filesystem;
using namespace rgbdflow;

namespace {

double cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

std::vector<cv::Mat> corridor(int n) {  // the main job's camera: corridor, seed 7, depth 3 m
  synth::SourceOptions o;
  o.scene = synth::SceneKind::kCorridor;
  o.depth_max_m = 3.0;
  o.seed = 7;
  synth::Source source(o);
  std::vector<cv::Mat> out;
  for (int k = 0; k < n; ++k) out.push_back(source.render(k * source.frames() / n).frame.color);
  return out;
}

std::vector<cv::Mat> tum(const fs::path& dir, int n) {
  std::ifstream list(dir / "rgb.txt");
  std::vector<std::string> files;
  for (std::string line; std::getline(list, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream is(line);
    double stamp = 0;
    std::string file;
    if (is >> stamp >> file) files.push_back(file);
  }
  std::vector<cv::Mat> out;
  for (int k = 0; k < n && !files.empty(); ++k) {
    const fs::path f = dir / files[static_cast<std::size_t>(k) * files.size() / static_cast<std::size_t>(n)];
    cv::Mat img = cv::imread(f.string(), cv::IMREAD_COLOR);
    if (img.empty()) {
      std::fprintf(stderr, "bench_sift_octave: cannot read %s\n", f.string().c_str());
      std::exit(1);
    }
    out.push_back(img);
  }
  return out;
}

void run(const char* name, const std::vector<cv::Mat>& frames, colour::SiftOptions o) {
  std::vector<cv::Mat> grey(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) cv::cvtColor(frames[i], grey[i], cv::COLOR_BGR2GRAY);
  const auto n = static_cast<double>(frames.size());
  double full_ms[2] = {0, 0};
  for (const int first : {-1, 0}) {
    o.first_octave = first;
    colour::DogOptions dog;
    dog.n_octave_layers = o.n_octave_layers;
    dog.contrast_threshold = o.contrast_threshold;
    dog.edge_threshold = o.edge_threshold;
    const colour::SiftDetector sift(o);
    (void)sift.detect(frames[0]);  // first-call costs out of the timing
    double detect = 0, full = 0, keypoints = 0, doubled = 0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      std::vector<cv::KeyPoint> kps;
      double t0 = cpu_ms();
      if (first < 0) {
        cv::SIFT::create(0, o.n_octave_layers, o.contrast_threshold, o.edge_threshold)->detect(grey[i], kps);
      } else {
        kps = colour::detect_dog_keypoints(grey[i], dog);
      }
      detect += cpu_ms() - t0;
      t0 = cpu_ms();
      const auto r = sift.detect(frames[i]);
      full += cpu_ms() - t0;
      keypoints += static_cast<double>(r.keypoints.size());
      for (const auto& k : r.keypoints) doubled += (k.octave & 255) == 255;  // octave -1
    }
    full_ms[first + 1] = full / n;
    std::printf("%-12s %12d %14.0f %14.0f %12.1f %18.1f %10.2f\n", name, first, keypoints / n, doubled / n,
                detect / n, full / n, full_ms[0] > 0 ? full_ms[first + 1] / full_ms[0] : 1.0);
  }
}

}  // namespace

int main(int argc, char** argv) {
  int n = 10;
  std::string data;
  colour::SiftOptions o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--frames" && i + 1 < argc) {
      n = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--data" && i + 1 < argc) {
      data = argv[++i];
    } else if (a == "--contrast" && i + 1 < argc) {
      o.contrast_threshold = std::atof(argv[++i]);
    } else if (a == "--edge" && i + 1 < argc) {
      o.edge_threshold = std::atof(argv[++i]);
    } else if (a == "--layers" && i + 1 < argc) {
      o.n_octave_layers = std::atoi(argv[++i]);
    } else {
      std::fprintf(
          stderr,
          "usage: bench_sift_octave [--frames N] [--data DIR] [--contrast C] [--edge R] [--layers S]\n");
      return 1;
    }
  }
  if (data.empty()) {
    const char* env = std::getenv("RGBDFLOW_TEST_DATA");
    data = (fs::path(env ? env : "../shared/data") / "kitchen-300").string();
  }
  colour::set_opencv_threads(1);
  std::printf(
      "SIFT, one thread, %d frames per input, contrast %.3f, edge %.1f, %d layers; CPU ms per frame\n\n", n,
      o.contrast_threshold, o.edge_threshold, o.n_octave_layers);
  std::printf("%-12s %12s %14s %14s %12s %18s %10s\n", "input", "first_octave", "keypoints/f", "of octave -1",
              "detect ms", "detect+describe ms", "ratio");
  run("corridor", corridor(n), o);
  if (fs::is_regular_file(fs::path(data) / "rgb.txt")) {
    run("kitchen-300", tum(data, n), o);
  } else {
    std::printf("kitchen-300: %s not present, skipped\n", data.c_str());
  }
  return 0;
}
