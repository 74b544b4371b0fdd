// gt_pose: the ground truth of each RgbdFrame (T_world_camera_gt, from the dataset or
// the synthetic renderer) as a PoseStamped, e.g. for trajectory_writer, `ate` or
// `rgbdflow eval`; valid = false ("no ground truth") when the frame has none.
// Threading: stateless (may run as `parallel: N`).
//
//   gt: { type: gt_pose, inputs: { frame: camera.frame } }
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {

class GtPoseNode : public Node {
 public:
  static constexpr Input<RgbdFrame> kFrame{"frame", "frame with T_world_camera_gt"};
  static constexpr Output<PoseStamped> kPose{"pose", "ground-truth camera pose (invalid when unknown)"};

  static void describe(NodeSpec& s) {
    s.doc("Ground-truth pose of each RGB-D frame as a PoseStamped.").traits(kStateless);
    s.input(kFrame).output(kPose);
  }
  explicit GtPoseNode(const NodeConfig& /*config*/) {}

  void process(Context& ctx) override {
    const auto frame = ctx.get(kFrame);
    PoseStamped p;
    p.stamp_s = frame->stamp_s;
    if (frame->T_world_camera_gt) {
      p.T_world_camera = *frame->T_world_camera_gt;
    } else {
      p.valid = false;
      p.status = "no ground truth";
    }
    ctx.emit(kPose, std::move(p));
  }
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::GtPoseNode, "gt_pose")
