// The type table: every IDL type with its echo line, and the converters from
// rgbdflow payload types (graph/types) to IDL types and back. One block per type.
#include <algorithm>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "direct_types.hpp"
#include "image_codec.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow_msgs/BoxMeasurementPubSubTypes.h"
#include "rgbdflow_msgs/FeatureStatsPubSubTypes.h"
#include "rgbdflow_msgs/ImagePubSubTypes.h"
#include "rgbdflow_msgs/MapUpdatePubSubTypes.h"
#include "rgbdflow_msgs/MeshPubSubTypes.h"
#include "rgbdflow_msgs/PointCloudPubSubTypes.h"
#include "rgbdflow_msgs/PosePubSubTypes.h"
#include "rgbdflow_msgs/RegistrationReportPubSubTypes.h"
#include "rgbdflow_msgs/RelativePosePubSubTypes.h"
#include "rgbdflow_msgs/ReportTextPubSubTypes.h"
#include "rgbdflow_msgs/TelemetryPubSubTypes.h"
#include "rgbdflow_msgs/TrajectorySamplePubSubTypes.h"
#include "types.hpp"
#if __has_include("rgbdflow/types/tsdf.hpp")
#define RGBDFLOW_DDS_HAVE_MAP_UPDATE 1
#endif

namespace rgbdflow::dds {

namespace {

constexpr bool kLarge = true;
constexpr bool kSmall = false;

/// Quaternions leave with qw >= 0 (the hemisphere trajectory.txt uses), so that
/// consecutive poses of a smooth motion are continuous for a consumer that
/// interpolates or plots their components. q and -q are the same rotation.
void to_idl(const Eigen::Isometry3d& T, msgs::Transform3& out) {
  Eigen::Quaterniond q(T.rotation());
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  out.translation({T.translation().x(), T.translation().y(), T.translation().z()});
  out.rotation_xyzw({q.x(), q.y(), q.z(), q.w()});
}

Eigen::Isometry3d from_idl(const msgs::Transform3& in) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const auto& r = in.rotation_xyzw();
  Eigen::Quaterniond q(r[3], r[0], r[1], r[2]);
  if (q.norm() < 1e-12) q = Eigen::Quaterniond::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(in.translation()[0], in.translation()[1], in.translation()[2]);
  return T;
}

void to_idl(const PinholeCamera& c, msgs::CameraIntrinsics& out) {
  out.width(c.width);
  out.height(c.height);
  out.fx(c.fx);
  out.fy(c.fy);
  out.cx(c.cx);
  out.cy(c.cy);
}

PinholeCamera from_idl(const msgs::CameraIntrinsics& in) {
  return {in.width(), in.height(), in.fx(), in.fy(), in.cx(), in.cy()};
}

std::string fmt_transform(const msgs::Transform3& t) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "t=[%.4f %.4f %.4f] q=[%.4f %.4f %.4f %.4f]", t.translation()[0],
                t.translation()[1], t.translation()[2], t.rotation_xyzw()[0], t.rotation_xyzw()[1],
                t.rotation_xyzw()[2], t.rotation_xyzw()[3]);
  return buf;
}

/// Registers payload type P published as Idl. `to` fills the payload part of a new
/// sample (the header is filled by the caller); `from` (may be null) rebuilds P.
template <class P, class Idl>
void add(TypeTable& table, const IdlType& idl, std::vector<std::string> encodings,
         void (*to)(const P&, const ConvertOptions&, Idl&), void (*from)(const Idl&, P&) = nullptr) {
  Converter c;
  c.payload = std::string(PayloadName<P>::value);
  c.idl = &idl;
  c.encodings = std::move(encodings);
  c.fill = [to](const Packet& packet, const ConvertOptions& o, void* out) {
    auto in = packet.as<P>();
    if (!in) throw std::invalid_argument("packet is not a " + std::string(PayloadName<P>::value));
    to(*in, o, *static_cast<Idl*>(out));
  };
  c.to_idl = [fill = c.fill](const Packet& packet, const ConvertOptions& o) -> std::shared_ptr<void> {
    auto out = std::make_shared<Idl>();
    fill(packet, o, out.get());
    return out;
  };

  if (from != nullptr) {
    c.from_idl = [from](const void* sample) {
      const auto& in = *static_cast<const Idl*>(sample);
      auto out = std::make_shared<P>();
      from(in, *out);
      return make_packet<P>(to_header(in.header()), std::shared_ptr<const P>(std::move(out)));
    };
  }
  table.add_converter(std::move(c));
}

// ---- echo lines (rgbdflow monitor --topic) -------------------------------------------

std::string echo_pose(const msgs::Pose& s) {
  return echo_header(s.header()) + " valid=" + (s.valid() ? "1 " : "0 ") + fmt_transform(s.T_world_camera()) +
         (s.status().empty() ? "" : " status=\"" + s.status() + "\"");
}
std::string echo_relative(const msgs::RelativePose& s) {
  return echo_header(s.header()) + " ref=" + std::to_string(s.ref_seq()) +
         " cur=" + std::to_string(s.cur_seq()) + " valid=" + (s.valid() ? "1" : "0") +
         " up_to_scale=" + (s.up_to_scale() ? "1 " : "0 ") + fmt_transform(s.T_ref_cur()) +
         " inliers=" + std::to_string(s.inliers()) + " residual=" + std::to_string(s.residual());
}
std::string echo_trajectory(const msgs::TrajectorySample& s) {
  return echo_header(s.header()) + " index=" + std::to_string(s.index()) + " " +
         fmt_transform(s.T_world_camera()) +
         (s.has_ground_truth() ? " err_t_m=" + std::to_string(s.translation_error_m()) +
                                     " err_r_deg=" + std::to_string(s.rotation_error_deg())
                               : "");
}
std::string echo_features(const msgs::FeatureStats& s) {
  return echo_header(s.header()) + " detector=" + s.detector() +
         " keypoints=" + std::to_string(s.keypoints()) + " matches=" + std::to_string(s.matches()) +
         " inliers=" + std::to_string(s.inliers());
}
std::string echo_registration(const msgs::RegistrationReport& s) {
  return echo_header(s.header()) + " kind=" + s.kind() + " valid=" + (s.valid() ? "1" : "0") +
         " scale=" + std::to_string(s.scale()) + " inliers=" + std::to_string(s.inliers()) +
         " iterations=" + std::to_string(s.iterations().size()) + " " + fmt_transform(s.T_depth_sfm());
}
std::string echo_report(const msgs::ReportText& s) {
  return echo_header(s.header()) + " name=" + s.name() + " json_bytes=" + std::to_string(s.json().size()) +
         " markdown_bytes=" + std::to_string(s.markdown().size());
}
std::string echo_cloud(const msgs::PointCloud& s) {
  return echo_header(s.header()) + " frame=" + s.frame() + " points=" + std::to_string(s.count()) +
         " normals=" + (s.normals().empty() ? "0" : "1") + " colors=" + (s.rgb().empty() ? "0" : "1");
}
std::string echo_mesh(const msgs::Mesh& s) {
  return echo_header(s.header()) + " vertices=" + std::to_string(s.vertices().size() / 3) +
         " triangles=" + std::to_string(s.triangles().size() / 3) +
         " colors=" + (s.rgb().empty() ? "0" : "1");
}
std::string image_str(const msgs::Image& s) {
  return std::to_string(s.width()) + "x" + std::to_string(s.height()) + " " + s.encoding() + " " +
         std::to_string(s.data().size()) + "B";
}
std::string echo_image(const msgs::Image& s) { return echo_header(s.header()) + " " + image_str(s); }
std::string echo_rgbd(const msgs::RgbdImage& s) {
  return echo_header(s.header()) + " index=" + std::to_string(s.index()) + " color=" + image_str(s.color()) +
         " depth=" + image_str(s.depth()) + " source=" + s.source();
}
std::string echo_map(const msgs::MapUpdate& s) {
  return echo_header(s.header()) + " grid=" + s.grid_name() + " revision=" + std::to_string(s.revision()) +
         " voxel_m=" + std::to_string(s.voxel_m()) + " blocks=" + std::to_string(s.blocks().size()) +
         " removed=" + std::to_string(s.removed().size() / 3) + " full=" + (s.full() ? "1" : "0");
}
std::string echo_box(const msgs::BoxMeasurement& s) {
  char buf[200];
  std::snprintf(buf, sizeof buf, " label=%s valid=%d status=%s l=%.4f w=%.4f h=%.4f m vol=%.6f m3 conf=%.3f",
                s.label().c_str(), s.valid() ? 1 : 0, s.status().c_str(), s.length_m(), s.width_m(),
                s.height_m(), s.volume_m3(), s.confidence());
  return echo_header(s.header()) + buf;
}
std::string echo_telemetry(const msgs::Telemetry& s) {
  return echo_header(s.header()) + " graph=" + s.graph() + " host=" + s.host() +
         " pid=" + std::to_string(s.pid()) + " elapsed_s=" + std::to_string(s.elapsed_s()) +
         " nodes=" + std::to_string(s.nodes().size()) + " edges=" + std::to_string(s.edges().size()) +
         " topics=" + std::to_string(s.topics().size());
}

// ---- images: shared by the IDL converters and the direct types ------------------------------

void image_meta(const Image& in, const ConvertOptions& o, msgs::Image& out, ImageBytes& bytes) {
  encode_image_view(in.image, o.encoding, o.jpeg_quality, out, bytes);
  out.name(in.name);
}

/// Every member of the RgbdImage but the two data sequences, whose bytes go to color / depth.
void rgbd_meta(const RgbdFrame& in, const ConvertOptions& o, msgs::RgbdImage& out, ImageBytes& color,
               ImageBytes& depth) {
  encode_image_view(in.color, o.encoding, o.jpeg_quality, out.color(), color);
  const std::string depth_enc =
      !o.depth_encoding.empty() ? o.depth_encoding : (o.encoding == "raw" ? "raw" : "png");
  encode_image_view(in.depth, depth_enc, o.jpeg_quality, out.depth(), depth);
  to_idl(in.color_camera, out.color().camera());
  to_idl(in.depth_camera, out.depth().camera());
  to_idl(in.T_color_depth, out.T_color_depth());
  out.stamp_s(in.stamp_s);
  out.has_ground_truth(in.T_world_camera_gt.has_value());
  if (in.T_world_camera_gt) to_idl(*in.T_world_camera_gt, out.T_world_camera_gt());
  out.source(in.source);
  out.index(in.index);
}

/// Every member of the RgbdFrame but the two images.
void rgbd_from_meta(const msgs::RgbdImage& in, RgbdFrame& out) {
  out.color_camera = from_idl(in.color().camera());
  out.depth_camera = from_idl(in.depth().camera());
  out.T_color_depth = from_idl(in.T_color_depth());
  out.stamp_s = in.stamp_s();
  if (in.has_ground_truth()) out.T_world_camera_gt = from_idl(in.T_world_camera_gt());
  out.source = in.source();
  out.index = in.index();
}

/// The direct (zero-copy) type of payload P: `to` fills a sample sharing P's buffers,
/// `from` rebuilds P from a sample just taken (moving its buffers out).
template <class P, class Sample, class PubSub>
DirectType direct_type(void (*to)(const P&, const ConvertOptions&, Sample&), void (*from)(Sample&, P&)) {
  DirectType d;
  d.make_pubsub = [] { return new PubSub(); };
  d.create = [] { return std::static_pointer_cast<void>(std::make_shared<Sample>()); };
  d.header = [](void* s) -> msgs::MessageHeader& { return static_cast<Sample*>(s)->meta.header(); };
  d.to_sample = [to](const Packet& packet, const ConvertOptions& o) -> std::shared_ptr<void> {
    auto in = packet.as<P>();
    if (!in) throw std::invalid_argument("packet is not a " + std::string(PayloadName<P>::value));
    auto out = std::make_shared<Sample>();
    to(*in, o, *out);
    return out;
  };
  d.from_sample = [from](void* sample) {
    auto& in = *static_cast<Sample*>(sample);
    auto out = std::make_shared<P>();
    from(in, *out);
    return make_packet<P>(to_header(in.meta.header()), std::shared_ptr<const P>(std::move(out)));
  };
  return d;
}

// ---- converters ---------------------------------------------------------------------------

void register_all(TypeTable& t) {
  add<PoseStamped>(
      t, t.idl<msgs::Pose, msgs::PosePubSubType>(kSmall, echo_pose), {},
      +[](const PoseStamped& in, const ConvertOptions&, msgs::Pose& out) {
        out.stamp_s(in.stamp_s);
        to_idl(in.T_world_camera, out.T_world_camera());
        out.valid(in.valid);
        out.status(in.status);
      },
      +[](const msgs::Pose& in, PoseStamped& out) {
        out.stamp_s = in.stamp_s();
        out.T_world_camera = from_idl(in.T_world_camera());
        out.valid = in.valid();
        out.status = in.status();
      });

  add<RelativePose>(
      t, t.idl<msgs::RelativePose, msgs::RelativePosePubSubType>(kSmall, echo_relative), {},
      +[](const RelativePose& in, const ConvertOptions&, msgs::RelativePose& out) {
        to_idl(in.T_ref_cur, out.T_ref_cur());
        out.ref_seq(in.ref_seq);
        out.cur_seq(in.cur_seq);
        out.up_to_scale(in.up_to_scale);
        out.valid(in.valid);
        out.status(in.status);
        out.inliers(in.inliers);
        out.residual(in.residual);
      },
      +[](const msgs::RelativePose& in, RelativePose& out) {
        out.T_ref_cur = from_idl(in.T_ref_cur());
        out.ref_seq = in.ref_seq();
        out.cur_seq = in.cur_seq();
        out.up_to_scale = in.up_to_scale();
        out.valid = in.valid();
        out.status = in.status();
        out.inliers = in.inliers();
        out.residual = in.residual();
      });

  add<PointCloud>(
      t, t.idl<msgs::PointCloud, msgs::PointCloudPubSubType>(kLarge, echo_cloud), {},
      +[](const PointCloud& in, const ConvertOptions&, msgs::PointCloud& out) {
        out.frame(in.frame);
        out.count(static_cast<std::uint32_t>(in.points.size()));
        auto pack = [](const std::vector<Eigen::Vector3f>& v, std::vector<float>& o) {
          o.resize(v.size() * 3);
          for (std::size_t i = 0; i < v.size(); ++i)
            std::copy(v[i].data(), v[i].data() + 3, o.data() + 3 * i);
        };
        pack(in.points, out.xyz());
        pack(in.normals, out.normals());
        out.rgb().resize(in.colors.size() * 3);
        for (std::size_t i = 0; i < in.colors.size(); ++i)
          std::copy(in.colors[i].begin(), in.colors[i].end(), out.rgb().begin() + 3 * i);
      },
      +[](const msgs::PointCloud& in, PointCloud& out) {
        out.frame = in.frame();
        auto unpack = [](const std::vector<float>& v, std::vector<Eigen::Vector3f>& o) {
          o.resize(v.size() / 3);
          for (std::size_t i = 0; i < o.size(); ++i)
            o[i] = Eigen::Vector3f(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
        };
        unpack(in.xyz(), out.points);
        unpack(in.normals(), out.normals);
        out.colors.resize(in.rgb().size() / 3);
        for (std::size_t i = 0; i < out.colors.size(); ++i)
          out.colors[i] = {in.rgb()[3 * i], in.rgb()[3 * i + 1], in.rgb()[3 * i + 2]};
      });

  add<TriangleMesh>(
      t, t.idl<msgs::Mesh, msgs::MeshPubSubType>(kLarge, echo_mesh), {},
      +[](const TriangleMesh& in, const ConvertOptions&, msgs::Mesh& out) {
        out.vertices().resize(in.vertices.size() * 3);
        for (std::size_t i = 0; i < in.vertices.size(); ++i)
          std::copy(in.vertices[i].data(), in.vertices[i].data() + 3, out.vertices().data() + 3 * i);
        out.triangles().resize(in.triangles.size() * 3);
        for (std::size_t i = 0; i < in.triangles.size(); ++i)
          for (int k = 0; k < 3; ++k)
            out.triangles()[3 * i + k] = static_cast<std::uint32_t>(in.triangles[i][k]);
        out.rgb().resize(in.colors.size() * 3);
        for (std::size_t i = 0; i < in.colors.size(); ++i)
          std::copy(in.colors[i].begin(), in.colors[i].end(), out.rgb().begin() + 3 * i);
      },
      +[](const msgs::Mesh& in, TriangleMesh& out) {
        const auto& v = in.vertices();
        out.vertices.resize(v.size() / 3);
        for (std::size_t i = 0; i < out.vertices.size(); ++i)
          out.vertices[i] = Eigen::Vector3f(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
        const auto& f = in.triangles();
        out.triangles.resize(f.size() / 3);
        for (std::size_t i = 0; i < out.triangles.size(); ++i)
          out.triangles[i] = Eigen::Vector3i(static_cast<int>(f[3 * i]), static_cast<int>(f[3 * i + 1]),
                                             static_cast<int>(f[3 * i + 2]));
        out.colors.resize(in.rgb().size() / 3);
        for (std::size_t i = 0; i < out.colors.size(); ++i)
          out.colors[i] = {in.rgb()[3 * i], in.rgb()[3 * i + 1], in.rgb()[3 * i + 2]};
      });

  add<Image>(
      t, t.idl<msgs::Image, msgs::ImagePubSubType>(kLarge, echo_image), {"raw", "jpeg", "png"},
      +[](const Image& in, const ConvertOptions& o, msgs::Image& out) {
        ImageBytes bytes;
        image_meta(in, o, out, bytes);
        copy_bytes(bytes, out.data());
      },
      +[](const msgs::Image& in, Image& out) {
        out.image = decode_image(in, true);
        out.name = in.name();
      });
  t.set_direct("Image", direct_type<Image, DirectImage, DirectImagePubSubType>(
                            +[](const Image& in, const ConvertOptions& o, DirectImage& out) {
                              image_meta(in, o, out.meta, out.data);
                            },
                            +[](DirectImage& in, Image& out) {
                              out.image = decode_image_view(in.meta, in.data, true);
                              out.name = in.meta.name();
                              in.data = {};
                            }));

  add<RgbdFrame>(
      t, t.idl<msgs::RgbdImage, msgs::RgbdImagePubSubType>(kLarge, echo_rgbd), {"raw", "jpeg", "png"},
      +[](const RgbdFrame& in, const ConvertOptions& o, msgs::RgbdImage& out) {
        ImageBytes color, depth;
        rgbd_meta(in, o, out, color, depth);
        copy_bytes(color, out.color().data());
        copy_bytes(depth, out.depth().data());
      },
      +[](const msgs::RgbdImage& in, RgbdFrame& out) {
        rgbd_from_meta(in, out);
        out.color = decode_image(in.color(), false);
        out.depth = decode_image(in.depth(), true);
      });
  t.set_direct("RgbdFrame", direct_type<RgbdFrame, DirectRgbdImage, DirectRgbdImagePubSubType>(
                                +[](const RgbdFrame& in, const ConvertOptions& o, DirectRgbdImage& out) {
                                  rgbd_meta(in, o, out.meta, out.color, out.depth);
                                },
                                +[](DirectRgbdImage& in, RgbdFrame& out) {
                                  rgbd_from_meta(in.meta, out);
                                  out.color = decode_image_view(in.meta.color(), in.color, false);
                                  out.depth = decode_image_view(in.meta.depth(), in.depth, true);
                                  in.color = {};
                                  in.depth = {};
                                }));

  add<Report>(
      t, t.idl<msgs::ReportText, msgs::ReportTextPubSubType>(kSmall, echo_report), {},
      +[](const Report& in, const ConvertOptions&, msgs::ReportText& out) {
        out.name(in.name);
        out.json(in.json);
        out.markdown(in.markdown);
      },
      +[](const msgs::ReportText& in, Report& out) {
        out.name = in.name();
        out.json = in.json();
        out.markdown = in.markdown();
      });

  const IdlType& reg =
      t.idl<msgs::RegistrationReport, msgs::RegistrationReportPubSubType>(kSmall, echo_registration);
  add<Registration>(
      t, reg, {}, +[](const Registration& in, const ConvertOptions&, msgs::RegistrationReport& out) {
        out.kind("registration");
        out.valid(in.valid);
        out.status(in.status);
        out.scale(in.scale);
        out.scale_xyz({in.scale, in.scale, in.scale});
        to_idl(in.T_depth_sfm, out.T_depth_sfm());
        out.iterations().clear();  // the writer reuses its sample
        for (const auto& it : in.iterations) {
          msgs::RegistrationIteration r;
          r.threshold_m(it.threshold_m);
          r.iteration(it.iteration);
          r.check_points(it.check_points);
          r.mean_abs_error_m({it.mean_abs_error_m.x(), it.mean_abs_error_m.y(), it.mean_abs_error_m.z()});
          out.iterations().push_back(r);
        }
      });
  add<ScaleEstimate>(
      t, reg, {}, +[](const ScaleEstimate& in, const ConvertOptions&, msgs::RegistrationReport& out) {
        out.kind("scale");
        out.valid(in.valid);
        out.status(in.status);
        out.scale(in.scale);
        out.scale_xyz({in.scale_xyz.x(), in.scale_xyz.y(), in.scale_xyz.z()});
        out.per_axis(in.per_axis);
        out.ratios_used(in.ratios_used);
        out.inliers(in.inliers);
        out.sigma(in.sigma);
        to_idl(Eigen::Isometry3d::Identity(), out.T_depth_sfm());
      });

  // Keypoint / match statistics: counts and keypoint positions, never descriptors.
  const IdlType& stats = t.idl<msgs::FeatureStats, msgs::FeatureStatsPubSubType>(kSmall, echo_features);
  add<Features>(
      t, stats, {}, +[](const Features& in, const ConvertOptions&, msgs::FeatureStats& out) {
        out.cur_seq(in.seq);
        out.keypoints(static_cast<std::uint32_t>(in.keypoints.size()));
        double response = 0;
        out.keypoints_xy().clear();
        out.keypoints_xy().reserve(2 * in.keypoints.size());
        for (const auto& k : in.keypoints) {
          response += k.response;
          out.keypoints_xy().push_back(k.pt.x);
          out.keypoints_xy().push_back(k.pt.y);
        }
        out.mean_response(in.keypoints.empty() ? 0.0 : response / static_cast<double>(in.keypoints.size()));
        out.detector("sift");
      });
  add<Matches>(
      t, stats, {}, +[](const Matches& in, const ConvertOptions&, msgs::FeatureStats& out) {
        out.ref_seq(in.ref_seq);
        out.cur_seq(in.cur_seq);
        out.keypoints(in.cur ? static_cast<std::uint32_t>(in.cur->size()) : 0u);
        out.keypoints_ref(in.ref ? static_cast<std::uint32_t>(in.ref->size()) : 0u);
        out.matches(static_cast<std::uint32_t>(in.matches.size()));
        double d = 0;
        for (const auto& m : in.matches) d += m.distance;
        out.mean_distance(in.matches.empty() ? 0.0 : d / static_cast<double>(in.matches.size()));
        out.detector(in.keyframe ? "sift keyframe" : "sift");
      });

  // Map updates: the changed 8x8x8 leaf blocks only.
  [[maybe_unused]] const IdlType& map = t.idl<msgs::MapUpdate, msgs::MapUpdatePubSubType>(kLarge, echo_map);
#ifdef RGBDFLOW_DDS_HAVE_MAP_UPDATE
  add<MapUpdate>(
      t, map, {}, +[](const MapUpdate& in, const ConvertOptions&, msgs::MapUpdate& out) {
        out.grid_name(in.grid_name);
        out.voxel_m(in.voxel_m);
        out.truncation_m(in.truncation_m);
        out.revision(in.revision);
        out.full(in.full);
        out.blocks().resize(in.blocks.size());
        for (std::size_t i = 0; i < in.blocks.size(); ++i) {
          const MapBlock& b = in.blocks[i];
          msgs::LeafBlock& o = out.blocks()[i];
          o.origin({b.origin[0], b.origin[1], b.origin[2]});
          o.tsdf(b.tsdf);
          o.weight(b.weight);
          o.rgb(b.rgb);
          o.active_mask(b.active_mask);
        }
      });
#endif

  // Box dimensioning: millimetres in the payload, metres on the wire (SI, as every
  // other rgbdflow topic); the box pose is in the camera frame.
  add<BoxMeasurement>(
      t, t.idl<msgs::BoxMeasurement, msgs::BoxMeasurementPubSubType>(kSmall, echo_box), {},
      +[](const BoxMeasurement& in, const ConvertOptions&, msgs::BoxMeasurement& out) {
        out.label(std::to_string(in.object_index));
        out.valid(in.valid());
        out.status(in.status_name);
        out.length_m(in.dims_mm.x() * 1e-3);
        out.width_m(in.dims_mm.y() * 1e-3);
        out.height_m(in.dims_mm.z() * 1e-3);
        out.volume_m3(in.dims_mm.prod() * 1e-9);
        to_idl(in.T_camera_box, out.T_world_box());
        out.confidence(in.valid() ? (in.colour_refined ? 1.0 : 0.5) : 0.0);
        out.residual_m(in.top_rms_mm * 1e-3);
      },
      +[](const msgs::BoxMeasurement& in, BoxMeasurement& out) {
        out.object_index = std::stoi(in.label().empty() ? std::string("0") : in.label());
        out.status_name = in.status();
        out.status = in.valid() ? BoxStatus::kOk : BoxStatus::kNotABox;
        for (BoxStatus st : {BoxStatus::kOk, BoxStatus::kNoPlatform, BoxStatus::kTouchingBorder,
                             BoxStatus::kMultipleObjects, BoxStatus::kNotABox, BoxStatus::kNotStationary})
          if (in.status() == box_status_name(st)) out.status = st;
        out.dims_mm = Eigen::Vector3d(in.length_m(), in.width_m(), in.height_m()) * 1e3;
        out.T_camera_box = from_idl(in.T_world_box());
        out.colour_refined = in.confidence() > 0.75;
        out.top_rms_mm = in.residual_m() * 1e3;
      });

  // IDL types without a payload converter yet (other areas add theirs here).
  t.idl<msgs::TrajectorySample, msgs::TrajectorySamplePubSubType>(kSmall, echo_trajectory);
  t.idl<msgs::Telemetry, msgs::TelemetryPubSubType>(kSmall, echo_telemetry);
}

}  // namespace

Header to_header(const msgs::MessageHeader& h) {
  Header out;
  out.seq = h.seq();
  out.stamp_ns = h.stamp_ns();
  out.frame_id = h.frame_id();
  return out;
}

void fill_header(const Header& in, msgs::MessageHeader& out) {
  out.seq(in.seq);
  out.stamp_ns(in.stamp_ns);
  out.frame_id(in.frame_id);
}

std::string echo_header(const msgs::MessageHeader& h) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "seq=%llu stamp=%.6fs", static_cast<unsigned long long>(h.seq()),
                static_cast<double>(h.stamp_ns()) * 1e-9);
  std::string s = buf;
  if (!h.frame_id().empty()) s += " frame=" + h.frame_id();
  if (h.end_of_stream()) s += " END_OF_STREAM";
  return s;
}

TypeTable::TypeTable() { register_all(*this); }

const TypeTable& TypeTable::instance() {
  static const TypeTable table;
  return table;
}

const IdlType* TypeTable::find_idl(std::string_view name) const {
  auto it = idl_.find(name);
  return it == idl_.end() ? nullptr : &it->second;
}

const Converter* TypeTable::find_payload(std::string_view payload) const {
  auto it = converters_.find(payload);
  return it == converters_.end() ? nullptr : &it->second;
}

std::vector<std::string> TypeTable::payloads(bool subscribable_only) const {
  std::vector<std::string> out;
  for (const auto& [name, c] : converters_)
    if (!subscribable_only || c.from_idl) out.push_back(name);
  return out;
}

std::vector<std::string> TypeTable::idl_names() const {
  std::vector<std::string> out;
  for (const auto& [name, t] : idl_) out.push_back(name);
  return out;
}

std::vector<std::string> publishable_payloads() { return TypeTable::instance().payloads(false); }
std::vector<std::string> subscribable_payloads() { return TypeTable::instance().payloads(true); }
std::vector<std::string> idl_type_names() { return TypeTable::instance().idl_names(); }
std::string idl_type_of(std::string_view payload) {
  const Converter* c = TypeTable::instance().find_payload(payload);
  return c ? c->idl->name : "";
}

}  // namespace rgbdflow::dds
