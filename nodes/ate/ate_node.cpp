// ate: absolute trajectory error (TUM evaluate_ate definition, rigid Horn alignment) of
// up to three estimated trajectories against a reference (e.g. gt_pose), printed on
// stdout and written as a small Markdown table at the end of the stream. Invalid
// reference poses are left out; with none at all the run says so and succeeds.
// Threading: sink, one instance; use `align: any`.
//
//   ate: { type: ate, align: any, inputs: { reference: gt.pose, pose: trajectory.pose } }
#include <cstdio>
#include <fstream>
#include <vector>

#include "rgbdflow/eval/trajectory_eval.hpp"
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {

class AteNode : public Node {
 public:
  static constexpr Input<PoseStamped> kReference{"reference", "ground-truth poses"};
  static constexpr Input<PoseStamped> kPose{"pose", "estimated poses"};
  static constexpr Input<PoseStamped> kFinal{"final", "a second estimate", true};
  static constexpr Input<PoseStamped> kDepth{"depth", "a third estimate", true};

  static void describe(NodeSpec& s) {
    s.doc("ATE RMSE of estimated trajectories against a reference, printed at the end of the run.")
        .traits(kSink);
    s.input(kReference).input(kPose).input(kFinal).input(kDepth);
    s.param(&Options::file, "file", "Markdown table of the figures (\"\" = none; relative: the output dir)");
  }

  explicit AteNode(const NodeConfig& c) : name_(c.name) {
    const std::string file = c.params.bind<Options>().file;
    if (!file.empty()) path_ = c.output_path(file);
  }

  void process(Context& ctx) override {
    auto take = [&](const Input<PoseStamped>& port, std::vector<eval::TimedPose>& into) {
      if (const auto p = ctx.get(port); p && p->valid) into.push_back({p->stamp_s, p->T_world_camera});
    };
    take(kReference, ref_);
    take(kPose, est_[0]);
    take(kFinal, est_[1]);
    take(kDepth, est_[2]);
  }

  void flush(Context& /*ctx*/) override {
    if (ref_.size() < 3) {
      std::printf("%s: no ground truth (%zu reference poses): ATE not computed\n", name_.c_str(),
                  ref_.size());
      std::fflush(stdout);
      return;
    }
    const char* names[3] = {"pose", "final", "depth"};
    std::string table =
        "| trajectory | poses | ATE RMSE mm | mean mm | max mm |\n|---|---:|---:|---:|---:|\n";
    for (int i = 0; i < 3; ++i) {
      if (est_[i].empty()) continue;
      const eval::AteResult a = eval::evaluate_ate(ref_, est_[i]);
      if (!a.ok) {
        std::printf("%s: %s: %s\n", name_.c_str(), names[i], a.error.c_str());
        continue;
      }
      std::printf("%s: %s: ATE RMSE %.1f mm over %zu poses (rigid alignment)\n", name_.c_str(), names[i],
                  a.stats.rmse * 1e3, a.stats.count);
      char row[160];
      std::snprintf(row, sizeof row, "| %s | %zu | %.1f | %.1f | %.1f |\n", names[i], a.stats.count,
                    a.stats.rmse * 1e3, a.stats.mean * 1e3, a.stats.max * 1e3);
      table += row;
    }
    std::fflush(stdout);
    if (!path_.empty()) std::ofstream(path_) << table;
  }

 private:
  struct Options {
    std::string file = "ate.md";
  };
  std::string path_, name_;
  std::vector<eval::TimedPose> ref_;
  std::vector<eval::TimedPose> est_[3];
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::AteNode, "ate")
