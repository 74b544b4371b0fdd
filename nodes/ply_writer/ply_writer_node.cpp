// ply_writer: writes point clouds and/or triangle meshes as binary little-endian PLY
// in flush() (end of stream, error, Ctrl-C): the last cloud, or all clouds
// accumulated into one file, and the last mesh.
//
// Inputs:  cloud PointCloud    (optional)
//          mesh  TriangleMesh  (optional)
// Outputs: none (sink)
// Params:  file       string  cloud.ply  cloud output (relative: against the output dir)
//          mesh_file  string  mesh.ply   mesh output
//          accumulate bool    false      true: every cloud appended into one file; false: the last
// Threading: sink, one instance. With both inputs from different producers use `align: any`.
//
//   cloud_out:
//     type: ply_writer
//     inputs: { cloud: depth_cloud.cloud }
//     params: { file: clouds.ply, accumulate: true }
#include <memory>
#include <optional>

#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/io/ply.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {

class PlyWriterNode : public Node {
 public:
  static constexpr Input<PointCloud> kCloud{"cloud", "point cloud", true};
  static constexpr Input<TriangleMesh> kMesh{"mesh", "triangle mesh", true};

  static void describe(NodeSpec& s) {
    s.doc("Writes point clouds and meshes as binary PLY (in flush: end, error, Ctrl-C).").traits(kSink);
    s.input(kCloud).input(kMesh);
    s.param("file", "cloud.ply", "point cloud file (relative: against the output directory)");
    s.param("mesh_file", "mesh.ply", "mesh file (relative: against the output directory)");
    s.param("accumulate", false, "append every cloud into one file (false: keep the last cloud)");
  }

  explicit PlyWriterNode(const NodeConfig& c)
      : cloud_path_(c.output_path(c.params.get<std::string>("file"))),
        mesh_path_(c.output_path(c.params.get<std::string>("mesh_file"))),
        accumulate_(c.params.get<bool>("accumulate")) {}

  void process(Context& ctx) override {
    if (const auto c = ctx.get(kCloud)) {
      if (!accumulate_)
        last_ = c;  // shared, not copied
      else if (!acc_)
        acc_ = *c;
      else
        append(*c);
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
    if (cloud) note(io::write_ply(cloud_path_, *cloud));
    if (mesh_) note(io::write_ply(mesh_path_, *mesh_));
    if (!errors.empty()) throw DataError(errors);
  }

 private:
  // Clouds with and without normals/colours mix: missing attributes are filled
  // (normal 0, grey) so the file stays consistent.
  void append(const PointCloud& c) {
    PointCloud& a = *acc_;
    const std::size_t n_old = a.points.size();
    const bool normals = !a.normals.empty() || !c.normals.empty();
    const bool colors = !a.colors.empty() || !c.colors.empty();
    a.points.insert(a.points.end(), c.points.begin(), c.points.end());
    if (normals) {
      a.normals.resize(n_old, Eigen::Vector3f::Zero());
      if (c.normals.empty())
        a.normals.resize(a.points.size(), Eigen::Vector3f::Zero());
      else
        a.normals.insert(a.normals.end(), c.normals.begin(), c.normals.end());
    }
    if (colors) {
      a.colors.resize(n_old, {128, 128, 128});
      if (c.colors.empty())
        a.colors.resize(a.points.size(), {128, 128, 128});
      else
        a.colors.insert(a.colors.end(), c.colors.begin(), c.colors.end());
    }
  }

  std::string cloud_path_, mesh_path_;
  bool accumulate_;
  std::shared_ptr<const PointCloud> last_;
  std::optional<PointCloud> acc_;
  std::shared_ptr<const TriangleMesh> mesh_;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::PlyWriterNode, "ply_writer")
