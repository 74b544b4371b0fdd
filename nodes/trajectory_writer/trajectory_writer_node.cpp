// trajectory_writer: collects poses and writes them as a TUM RGB-D trajectory
// ("timestamp tx ty tz qx qy qz qw", T_world_camera) in flush(): at end of stream,
// on error and on Ctrl-C, so every pose computed is kept. Invalid poses (an
// estimator that failed) are left out and counted in one warning.
//
// Inputs:  pose PoseStamped
// Outputs: none (sink)
// Params:  file     string  trajectory.txt  output file, relative to the run's output dir
//          stamp    string  pose            pose: PoseStamped::stamp_s; header: message stamp
// Threading: sink, one instance; process() only appends to memory.
//
//   traj_out:
//     type: trajectory_writer
//     inputs: { pose: gt.pose }
//     params: { file: trajectory_gt.txt }
#include <vector>

#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/io/trajectory.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {

class TrajectoryWriterNode : public Node {
 public:
  static constexpr Input<PoseStamped> kPose{"pose", "camera pose T_world_camera"};

  static void describe(NodeSpec& s) {
    s.doc("Writes poses as a TUM trajectory file (in flush: end, error, Ctrl-C).").traits(kSink);
    s.input(kPose);
    s.param("file", "trajectory.txt", "output file (relative: against the output directory)");
    s.param("stamp", "pose", "timestamp written: the pose's stamp_s or the message header stamp")
        .choices({"pose", "header"});
  }

  explicit TrajectoryWriterNode(const NodeConfig& c)
      : path_(c.output_path(c.params.get<std::string>("file"))),
        header_stamp_(c.params.get<std::string>("stamp") == "header"),
        name_(c.name) {}

  void process(Context& ctx) override {
    const auto pose = ctx.get(kPose);
    if (!pose->valid) {
      ++invalid_;
      return;
    }
    const double t = header_stamp_ ? ctx.header_of(kPose).stamp_s() : pose->stamp_s;
    poses_.push_back({t, pose->T_world_camera});
  }

  void flush(Context& ctx) override {
    if (invalid_ > 0 && invalid_ != warned_invalid_) {
      ctx.warn(std::to_string(invalid_) + " invalid pose(s) left out of " + path_);
      warned_invalid_ = invalid_;
    }
    const io::IoResult r = io::write_tum_trajectory(
        path_, poses_,
        "rgbdflow trajectory_writer '" + name_ + "': " + std::to_string(poses_.size()) + " poses");
    if (!r) throw DataError(r.error);
  }

 private:
  std::string path_;
  bool header_stamp_;
  std::string name_;
  std::vector<io::TimedPose> poses_;
  std::size_t invalid_ = 0;
  std::size_t warned_invalid_ = 0;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::TrajectoryWriterNode, "trajectory_writer")
