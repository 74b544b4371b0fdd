// ply_writer: writes point clouds and/or triangle meshes as binary little-endian PLY
// (algo/io) in flush() (end of stream, error, Ctrl-C): the last cloud, or all clouds
// accumulated into one file, and the last mesh. Sink, one instance; with both inputs
// from different producers use `align: any`.
//   cloud_out: { type: ply_writer, inputs: { cloud: depth_cloud.cloud }, params: { accumulate: true } }
#include <memory>
#include <optional>
#include <string>

#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/io/ply.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {

class PlyWriterNode : public Node {
  struct Options {
    std::string file = "cloud.ply";
    std::string mesh_file = "mesh.ply";
    bool accumulate = false;
  };

 public:
  static constexpr Input<PointCloud> kCloud{"cloud", "point cloud", true};
  static constexpr Input<TriangleMesh> kMesh{"mesh", "triangle mesh", true};

  static void describe(NodeSpec& s) {
    s.doc("Writes point clouds and meshes as binary PLY (in flush: end, error, Ctrl-C).").traits(kSink);
    s.input(kCloud).input(kMesh);
    s.param(&Options::file, "file", "point cloud file (relative: against the output directory)");
    s.param(&Options::mesh_file, "mesh_file", "mesh file (relative: against the output directory)");
    s.param(&Options::accumulate, "accumulate",
            "append every cloud into one file (false: keep the last cloud)");
  }

  explicit PlyWriterNode(const NodeConfig& c) : o_(c.params.bind<Options>()) {
    o_.file = c.output_path(o_.file);
    o_.mesh_file = c.output_path(o_.mesh_file);
  }

  void process(Context& ctx) override {
    if (const auto c = ctx.get(kCloud)) {
      if (!o_.accumulate)
        last_ = c;  // shared, not copied
      else if (!acc_)
        acc_ = *c;
      else
        io::append_cloud(*acc_, *c);
    }
    if (const auto m = ctx.get(kMesh)) mesh_ = m;
  }

  void flush(Context& /*ctx*/) override {
    // Both files are attempted; every failure is reported (each write is atomic).
    std::string errors;
    auto note = [&](const io::IoResult& r) {
      if (!r) errors += (errors.empty() ? "" : "; ") + r.error;
    };
    const PointCloud* cloud = acc_ ? &*acc_ : last_.get();
    if (cloud) note(io::write_ply(o_.file, *cloud));
    if (mesh_) note(io::write_ply(o_.mesh_file, *mesh_));
    if (!errors.empty()) throw DataError(errors);
  }

 private:
  Options o_;
  std::shared_ptr<const PointCloud> last_;
  std::optional<PointCloud> acc_;
  std::shared_ptr<const TriangleMesh> mesh_;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::PlyWriterNode, "ply_writer")
