// The type table: every IDL type with its echo line, and the converters from
// rgbdflow payload types (rgbdflow/payloads.hpp) to IDL types and back: one field table per
// type (fields.hpp), custom code only for the image encodings.
#include <cstdio>
#include <stdexcept>

#include "direct_types.hpp"
#include "fields.hpp"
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

namespace rgbdflow::dds {

namespace {

std::string fmt_transform(const msgs::Transform3& t) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "t=[%.4f %.4f %.4f] q=[%.4f %.4f %.4f %.4f]", t.translation()[0],
                t.translation()[1], t.translation()[2], t.rotation_xyzw()[0], t.rotation_xyzw()[1],
                t.rotation_xyzw()[2], t.rotation_xyzw()[3]);
  return buf;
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

// ---- values computed for the statistics topics --------------------------------------------

std::uint32_t u32(std::size_t n) { return static_cast<std::uint32_t>(n); }
std::uint32_t keypoint_count(const std::shared_ptr<const Features>& f) { return f ? u32(f->size()) : 0u; }

double mean_response(const std::vector<cv::KeyPoint>& keypoints) {
  double sum = 0;
  for (const auto& k : keypoints) sum += k.response;
  return keypoints.empty() ? 0.0 : sum / static_cast<double>(keypoints.size());
}

std::vector<float> keypoints_xy(const std::vector<cv::KeyPoint>& keypoints) {
  std::vector<float> xy;
  xy.reserve(2 * keypoints.size());
  for (const auto& k : keypoints) xy.insert(xy.end(), {k.pt.x, k.pt.y});
  return xy;
}

double mean_distance(const std::vector<Match>& matches) {
  double sum = 0;
  for (const auto& m : matches) sum += m.distance;
  return matches.empty() ? 0.0 : sum / static_cast<double>(matches.size());
}

BoxStatus box_status_of(const std::string& name, bool valid) {
  BoxStatus status = valid ? BoxStatus::kOk : BoxStatus::kNotABox;
  for (BoxStatus s : {BoxStatus::kOk, BoxStatus::kNoPlatform, BoxStatus::kTouchingBorder,
                      BoxStatus::kMultipleObjects, BoxStatus::kNotABox, BoxStatus::kNotStationary})
    if (name == box_status_name(s)) status = s;
  return status;
}

}  // namespace

// ---- field tables: each payload member named once, with the IDL member it goes to ------------

DDS_TABLE(Header, msgs::MessageHeader, DDS_SAME(seq), DDS_SAME(stamp_ns), DDS_SAME(frame_id));
DDS_TABLE(PinholeCamera, msgs::CameraIntrinsics, DDS_SAME(width), DDS_SAME(height), DDS_SAME(fx),
          DDS_SAME(fy), DDS_SAME(cx), DDS_SAME(cy));

DDS_TABLE(PoseStamped, msgs::Pose, DDS_SAME(stamp_s), DDS_SAME(T_world_camera), DDS_SAME(valid),
          DDS_SAME(status));
DDS_TABLE(RelativePose, msgs::RelativePose, DDS_SAME(T_ref_cur), DDS_SAME(ref_seq), DDS_SAME(cur_seq),
          DDS_SAME(up_to_scale), DDS_SAME(valid), DDS_SAME(status), DDS_SAME(inliers), DDS_SAME(residual));
DDS_TABLE(PointCloud, msgs::PointCloud, DDS_SAME(frame), DDS_OUT(count, u32(p.points.size())),
          DDS_FIELD(points, xyz), DDS_SAME(normals), DDS_FIELD(colors, rgb));
DDS_TABLE(TriangleMesh, msgs::Mesh, DDS_SAME(vertices), DDS_SAME(triangles), DDS_FIELD(colors, rgb));
DDS_TABLE(Report, msgs::ReportText, DDS_SAME(name), DDS_SAME(json), DDS_SAME(markdown));

DDS_TABLE(Registration::Iteration, msgs::RegistrationIteration, DDS_SAME(threshold_m), DDS_SAME(iteration),
          DDS_SAME(check_points), DDS_SAME(mean_abs_error_m));
DDS_TABLE(Registration, msgs::RegistrationReport, DDS_OUT(kind, "registration"), DDS_SAME(valid),
          DDS_SAME(status), DDS_SAME(scale), DDS_OUT(scale_xyz, std::array{p.scale, p.scale, p.scale}),
          DDS_SAME(T_depth_sfm), DDS_SAME(iterations));
DDS_TABLE(ScaleEstimate, msgs::RegistrationReport, DDS_OUT(kind, "scale"), DDS_SAME(valid), DDS_SAME(status),
          DDS_SAME(scale), DDS_SAME(scale_xyz), DDS_SAME(per_axis), DDS_SAME(ratios_used), DDS_SAME(inliers),
          DDS_SAME(sigma), DDS_OUT(T_depth_sfm, Eigen::Isometry3d::Identity()));

// Keypoint / match statistics: counts and keypoint positions, never descriptors.
DDS_TABLE(Features, msgs::FeatureStats, DDS_FIELD(seq, cur_seq), DDS_OUT(keypoints, u32(p.keypoints.size())),
          DDS_OUT(keypoints_xy, keypoints_xy(p.keypoints)),
          DDS_OUT(mean_response, mean_response(p.keypoints)), DDS_OUT(detector, "sift"));
DDS_TABLE(Matches, msgs::FeatureStats, DDS_SAME(ref_seq), DDS_SAME(cur_seq),
          DDS_OUT(keypoints, keypoint_count(p.cur)), DDS_OUT(keypoints_ref, keypoint_count(p.ref)),
          DDS_OUT(matches, u32(p.matches.size())), DDS_OUT(mean_distance, mean_distance(p.matches)),
          DDS_OUT(detector, p.keyframe ? "sift keyframe" : "sift"));

// Map updates: the changed 8x8x8 leaf blocks only.
DDS_TABLE(MapBlock, msgs::LeafBlock, DDS_SAME(origin), DDS_SAME(tsdf), DDS_SAME(weight), DDS_SAME(rgb),
          DDS_SAME(active_mask));
DDS_TABLE(MapUpdate, msgs::MapUpdate, DDS_SAME(grid_name), DDS_SAME(voxel_m), DDS_SAME(truncation_m),
          DDS_SAME(revision), DDS_SAME(full), DDS_SAME(blocks));

// Box dimensioning: millimetres in the payload, metres on the wire (SI, as every
// other rgbdflow topic); the box pose is in the camera frame.
DDS_TABLE(BoxMeasurement, msgs::BoxMeasurement, DDS_OUT(label, std::to_string(p.object_index)),
          DDS_IN(object_index, std::stoi(m.label().empty() ? std::string("0") : m.label())),
          DDS_OUT(valid, p.valid()), DDS_FIELD(status_name, status),
          DDS_IN(status, box_status_of(m.status(), m.valid())), DDS_SCALED(dims_mm.x(), length_m, 1e-3),
          DDS_SCALED(dims_mm.y(), width_m, 1e-3), DDS_SCALED(dims_mm.z(), height_m, 1e-3),
          DDS_OUT(volume_m3, p.dims_mm.prod() * 1e-9), DDS_FIELD(T_camera_box, T_world_box),
          DDS_OUT(confidence, p.valid() ? (p.colour_refined ? 1.0 : 0.5) : 0.0),
          DDS_IN(colour_refined, m.confidence() > 0.75), DDS_SCALED(top_rms_mm, residual_m, 1e-3));

// Images: every member but the pixels, which go through the image codec.
DDS_TABLE(Image, msgs::Image, DDS_SAME(name));
DDS_TABLE(RgbdFrame, msgs::RgbdImage, DDS_FIELD(color_camera, color().camera),
          DDS_FIELD(depth_camera, depth().camera), DDS_SAME(T_color_depth), DDS_SAME(stamp_s),
          DDS_OPTIONAL(T_world_camera_gt, has_ground_truth, T_world_camera_gt), DDS_SAME(source),
          DDS_SAME(index));

namespace {

// ---- images: the pixels per the publish options, into the IDL sample or the direct one -------

struct ImageCodec {
  static void meta(const Image& in, const ConvertOptions& o, msgs::Image& out, ImageBytes& bytes) {
    encode_image_view(in.image, o.encoding, o.jpeg_quality, out, bytes);
    kFields<Image, msgs::Image>.to(in, out);
  }
  static void to(const Image& in, const ConvertOptions& o, msgs::Image& out) {
    ImageBytes bytes;
    meta(in, o, out, bytes);
    copy_bytes(bytes, out.data());
  }
  static void to(const Image& in, const ConvertOptions& o, DirectImage& out) {
    meta(in, o, out.meta, out.data);
  }
  static void from(const msgs::Image& in, Image& out) {
    out.image = decode_image(in, true);
    kFields<Image, msgs::Image>.from(in, out);
  }
  static void from(DirectImage& in, Image& out) {
    out.image = decode_image_view(in.meta, in.data, true);
    kFields<Image, msgs::Image>.from(in.meta, out);
    in.data = {};
  }
};

struct RgbdCodec {
  static void meta(const RgbdFrame& in, const ConvertOptions& o, msgs::RgbdImage& out, ImageBytes& color,
                   ImageBytes& depth) {
    encode_image_view(in.color, o.encoding, o.jpeg_quality, out.color(), color);
    const std::string depth_enc =
        !o.depth_encoding.empty() ? o.depth_encoding : (o.encoding == "raw" ? "raw" : "png");
    encode_image_view(in.depth, depth_enc, o.jpeg_quality, out.depth(), depth);
    kFields<RgbdFrame, msgs::RgbdImage>.to(in, out);
  }
  static void to(const RgbdFrame& in, const ConvertOptions& o, msgs::RgbdImage& out) {
    ImageBytes color, depth;
    meta(in, o, out, color, depth);
    copy_bytes(color, out.color().data());
    copy_bytes(depth, out.depth().data());
  }
  static void to(const RgbdFrame& in, const ConvertOptions& o, DirectRgbdImage& out) {
    meta(in, o, out.meta, out.color, out.depth);
  }
  static void from(const msgs::RgbdImage& in, RgbdFrame& out) {
    kFields<RgbdFrame, msgs::RgbdImage>.from(in, out);
    out.color = decode_image(in.color(), false);
    out.depth = decode_image(in.depth(), true);
  }
  static void from(DirectRgbdImage& in, RgbdFrame& out) {
    kFields<RgbdFrame, msgs::RgbdImage>.from(in.meta, out);
    out.color = decode_image_view(in.meta.color(), in.color, false);
    out.depth = decode_image_view(in.meta.depth(), in.depth, true);
    in.color = {};
    in.depth = {};
  }
};

// ---- registration -------------------------------------------------------------------------

constexpr bool kLarge = true;
constexpr bool kSmall = false;
constexpr std::true_type kSubscribable;
constexpr std::false_type kPublishOnly;

/// An IDL type in the table, with its C++ type.
template <class Idl>
struct IdlRef {
  const IdlType& type;
};

template <class Idl, class PubSub>
IdlRef<Idl> idl(TypeTable& table, bool large, std::string (*echo)(const Idl&)) {
  IdlType t;
  t.name = PubSub().getName();
  t.large = large;
  t.make_pubsub = [] { return new PubSub(); };
  t.create = [] { return std::static_pointer_cast<void>(std::make_shared<Idl>()); };
  t.header = [](void* s) -> msgs::MessageHeader& { return static_cast<Idl*>(s)->header(); };
  t.echo = [echo](const void* s) { return echo(*static_cast<const Idl*>(s)); };
  return {table.add_idl(std::move(t))};
}

template <class P>
std::shared_ptr<const P> payload_of(const Packet& packet) {
  auto in = packet.as<P>();
  if (!in) throw std::invalid_argument("packet is not a " + std::string(PayloadName<P>::value));
  return in;
}

/// Registers payload P published as Idl, converted by Codec (default: the field table
/// of the pair); subscribable ones also convert back.
template <class P, class Codec = void, class Idl, bool kBack>
void add(TypeTable& table, IdlRef<Idl> idl, std::bool_constant<kBack>,
         std::vector<std::string> encodings = {}) {
  using C = std::conditional_t<std::is_void_v<Codec>, std::remove_cv_t<decltype(kFields<P, Idl>)>, Codec>;
  Converter c;
  c.payload = std::string(PayloadName<P>::value);
  c.idl = &idl.type;
  c.encodings = std::move(encodings);
  c.to_idl = [](const Packet& packet, const ConvertOptions& o) -> std::shared_ptr<void> {
    auto out = std::make_shared<Idl>();
    if constexpr (std::is_void_v<Codec>) {
      C::to(*payload_of<P>(packet), *out);
    } else {
      C::to(*payload_of<P>(packet), o, *out);
    }
    return out;
  };
  if constexpr (kBack) {
    c.from_idl = [](const void* sample) {
      const auto& in = *static_cast<const Idl*>(sample);
      auto out = std::make_shared<P>();
      C::from(in, *out);
      return make_packet<P>(to_header(in.header()), std::shared_ptr<const P>(std::move(out)));
    };
  }
  table.add_converter(std::move(c));
}

/// The direct (zero-copy) type of payload P: Codec::to fills a sample sharing P's
/// buffers, Codec::from rebuilds P from a sample just taken (moving its buffers out).
template <class P, class Codec, class Sample, class PubSub>
void add_direct(TypeTable& table) {
  DirectType d;
  d.make_pubsub = [] { return new PubSub(); };
  d.create = [] { return std::static_pointer_cast<void>(std::make_shared<Sample>()); };
  d.header = [](void* s) -> msgs::MessageHeader& { return static_cast<Sample*>(s)->meta.header(); };
  d.to_sample = [](const Packet& packet, const ConvertOptions& o) -> std::shared_ptr<void> {
    auto out = std::make_shared<Sample>();
    Codec::to(*payload_of<P>(packet), o, *out);
    return out;
  };
  d.from_sample = [](void* sample) {
    auto& in = *static_cast<Sample*>(sample);
    auto out = std::make_shared<P>();
    Codec::from(in, *out);
    return make_packet<P>(to_header(in.meta.header()), std::shared_ptr<const P>(std::move(out)));
  };
  table.set_direct(std::string(PayloadName<P>::value), std::move(d));
}

void register_all(TypeTable& t) {
  namespace m = msgs;
  add<PoseStamped>(t, idl<m::Pose, m::PosePubSubType>(t, kSmall, echo_pose), kSubscribable);
  add<RelativePose>(t, idl<m::RelativePose, m::RelativePosePubSubType>(t, kSmall, echo_relative),
                    kSubscribable);
  add<PointCloud>(t, idl<m::PointCloud, m::PointCloudPubSubType>(t, kLarge, echo_cloud), kSubscribable);
  add<TriangleMesh>(t, idl<m::Mesh, m::MeshPubSubType>(t, kLarge, echo_mesh), kSubscribable);
  add<Report>(t, idl<m::ReportText, m::ReportTextPubSubType>(t, kSmall, echo_report), kSubscribable);
  const std::vector<std::string> encodings = {"raw", "jpeg", "png"};
  add<Image, ImageCodec>(t, idl<m::Image, m::ImagePubSubType>(t, kLarge, echo_image), kSubscribable,
                         encodings);
  add_direct<Image, ImageCodec, DirectImage, DirectImagePubSubType>(t);
  add<RgbdFrame, RgbdCodec>(t, idl<m::RgbdImage, m::RgbdImagePubSubType>(t, kLarge, echo_rgbd), kSubscribable,
                            encodings);
  add_direct<RgbdFrame, RgbdCodec, DirectRgbdImage, DirectRgbdImagePubSubType>(t);
  const auto reg = idl<m::RegistrationReport, m::RegistrationReportPubSubType>(t, kSmall, echo_registration);
  add<Registration>(t, reg, kPublishOnly);
  add<ScaleEstimate>(t, reg, kPublishOnly);
  const auto stats = idl<m::FeatureStats, m::FeatureStatsPubSubType>(t, kSmall, echo_features);
  add<Features>(t, stats, kPublishOnly);
  add<Matches>(t, stats, kPublishOnly);
  add<MapUpdate>(t, idl<m::MapUpdate, m::MapUpdatePubSubType>(t, kLarge, echo_map), kPublishOnly);
  add<BoxMeasurement>(t, idl<m::BoxMeasurement, m::BoxMeasurementPubSubType>(t, kSmall, echo_box),
                      kSubscribable);
  // IDL types without a payload converter yet (other areas add theirs here).
  idl<m::TrajectorySample, m::TrajectorySamplePubSubType>(t, kSmall, echo_trajectory);
  idl<m::Telemetry, m::TelemetryPubSubType>(t, kSmall, echo_telemetry);
}

}  // namespace

Header to_header(const msgs::MessageHeader& h) {
  Header out;
  kFields<Header, msgs::MessageHeader>.from(h, out);
  return out;
}

void fill_header(const Header& in, msgs::MessageHeader& out) {
  kFields<Header, msgs::MessageHeader>.to(in, out);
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
