// trajectory_writer: collects poses and writes them as a TUM RGB-D trajectory
// ("timestamp tx ty tz qx qy qz qw", T_world_camera; algo/io) in flush(): at end of
// stream, on error and on Ctrl-C, so every pose computed is kept. Invalid poses (an
// estimator that failed) are left out and counted in one warning. Sink, one instance.
//   traj_out: { type: trajectory_writer, inputs: { pose: gt.pose }, params: { file: trajectory_gt.txt } }
#include <string>
#include <vector>

#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/io/trajectory.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {

class TrajectoryWriterNode : public Node {
  enum class Stamp { kPose, kHeader };
  struct Options {
    std::string file = "trajectory.txt";
    Stamp stamp = Stamp::kPose;
  };

 public:
  static constexpr Input<PoseStamped> kPose{"pose", "camera pose T_world_camera"};

  static void describe(NodeSpec& s) {
    s.doc("Writes poses as a TUM trajectory file (in flush: end, error, Ctrl-C).").traits(kSink);
    s.input(kPose);
    s.param(&Options::file, "file", "output file (relative: against the output directory)");
    s.param(&Options::stamp, "stamp", {{"pose", Stamp::kPose}, {"header", Stamp::kHeader}},
            "timestamp written: the pose's stamp_s or the message header stamp");
  }

  explicit TrajectoryWriterNode(const NodeConfig& c) : o_(c.params.bind<Options>()), name_(c.name) {
    o_.file = c.output_path(o_.file);
  }

  void process(Context& ctx) override {
    const auto pose = ctx.get(kPose);
    if (!pose->valid) {
      ++invalid_;
      return;
    }
    const double t = o_.stamp == Stamp::kHeader ? ctx.header_of(kPose).stamp_s() : pose->stamp_s;
    poses_.push_back({t, pose->T_world_camera});
  }

  void flush(Context& ctx) override {
    if (invalid_ > 0 && invalid_ != warned_invalid_) {
      ctx.warn(std::to_string(invalid_) + " invalid pose(s) left out of " + o_.file);
      warned_invalid_ = invalid_;
    }
    const io::IoResult r = io::write_tum_trajectory(
        o_.file, poses_,
        "rgbdflow trajectory_writer '" + name_ + "': " + std::to_string(poses_.size()) + " poses");
    if (!r) throw DataError(r.error);
  }

 private:
  Options o_;
  std::string name_;
  std::vector<io::TimedPose> poses_;
  std::size_t invalid_ = 0;
  std::size_t warned_invalid_ = 0;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::TrajectoryWriterNode, "trajectory_writer")
