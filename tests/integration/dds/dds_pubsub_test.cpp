// DDS layer tests without the executor: converters, load-time errors of the `dds`
// extension, publish/subscribe within one process across a transport (intra-process
// delivery off), across two processes, a killed subscriber, telemetry and echo.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <sstream>
#include <thread>

#include "dds_test_util.hpp"
#include "image_codec.hpp"
#include "rgbdflow/dds/dds.hpp"
#include "rgbdflow/dds/extension.hpp"
#include "rgbdflow/dds/monitor.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow_msgs/Image.h"
#include "rgbdflow_msgs/Pose.h"
#include "types.hpp"

using namespace rgbdflow;
using namespace std::chrono_literals;

namespace {

const std::string kPeer = DDS_PEER_PATH;

RgbdFrame make_frame(int w, int h, std::uint64_t index) {
  RgbdFrame f;
  f.color = cv::Mat(h, w, CV_8UC3);
  f.depth = cv::Mat(h, w, CV_32FC1);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      f.color.at<cv::Vec3b>(r, c) =
          cv::Vec3b(static_cast<uchar>(c), static_cast<uchar>(r), static_cast<uchar>(index));
      f.depth.at<float>(r, c) = 0.5f + 0.001f * static_cast<float>(c + r);  // mm-exact values
    }
  f.depth.at<float>(0, 0) = 0.0f;  // no measurement
  f.color_camera = {w, h, 500, 501, w / 2.0, h / 2.0};
  f.depth_camera = f.color_camera;
  f.T_color_depth.translation() = Eigen::Vector3d(0.025, 0, 0);
  f.stamp_s = 1.5 + static_cast<double>(index);
  f.T_world_camera_gt = Eigen::Isometry3d(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  f.source = "test";
  f.index = index;
  return f;
}

PoseStamped make_pose(double x) {
  PoseStamped p;
  p.T_world_camera = Eigen::Isometry3d(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()));
  p.T_world_camera.translation() = Eigen::Vector3d(x, 2, 3);
  p.stamp_s = x;
  return p;
}

Header header(std::uint64_t seq) {
  Header h;
  h.seq = seq;
  h.stamp_ns = static_cast<std::int64_t>(seq) * 33'000'000;
  h.frame_id = "camera";
  return h;
}

dds::DdsOptions options() {
  dds::DdsOptions o;
  o.domain = dds::test::unique_domain();
  o.intraprocess = "off";  // every sample of these tests crosses shared memory / UDP
  return o;
}

std::map<std::string, std::string> ext_options() {
  return {{"domain", std::to_string(dds::test::unique_domain())}, {"intraprocess", "off"}};
}

dds::PublishRequest request(const std::string& node, const std::string& port, const std::string& type,
                            const std::string& topic, std::map<std::string, std::string> o = {}) {
  dds::PublishRequest r;
  r.node = node;
  r.port = port;
  r.type = type;
  r.topic = topic;
  r.options = std::move(o);
  r.loc = {"graph.yaml", 12, 7};
  return r;
}

Packet roundtrip(const Packet& in, const dds::ConvertOptions& o = {}) {
  const auto* c = dds::TypeTable::instance().find_payload(in.type());
  EXPECT_NE(c, nullptr);
  auto sample = c->to_idl(in, o);
  dds::fill_header(in.header(), c->idl->header(sample.get()));
  return c->from_idl(sample.get());
}

}  // namespace

// ---- converters -----------------------------------------------------------------------------

TEST(DdsConvert, RgbdFrameRawIsExact) {
  auto in = std::make_shared<const RgbdFrame>(make_frame(64, 48, 3));
  const Packet out = roundtrip(make_packet<RgbdFrame>(header(7), in));
  auto f = out.as<RgbdFrame>();
  ASSERT_TRUE(f);
  EXPECT_EQ(out.header().seq, 7u);
  EXPECT_EQ(out.header().stamp_ns, 7 * 33'000'000LL);
  EXPECT_EQ(out.header().frame_id, "camera");
  EXPECT_EQ(cv::norm(f->color, in->color, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(f->depth, in->depth, cv::NORM_INF), 0.0);
  EXPECT_EQ(f->depth.type(), CV_32FC1);
  EXPECT_DOUBLE_EQ(f->color_camera.fy, 501);
  EXPECT_NEAR(f->T_color_depth.translation().x(), 0.025, 1e-12);
  ASSERT_TRUE(f->T_world_camera_gt.has_value());
  EXPECT_TRUE(f->T_world_camera_gt->isApprox(*in->T_world_camera_gt, 1e-9));
  EXPECT_EQ(f->index, 3u);
  EXPECT_EQ(f->source, "test");
}

TEST(DdsConvert, RgbdFrameCompressed) {
  auto in = std::make_shared<const RgbdFrame>(make_frame(64, 48, 1));
  dds::ConvertOptions png;
  png.encoding = "png";
  auto f = roundtrip(make_packet<RgbdFrame>(header(1), in), png).as<RgbdFrame>();
  ASSERT_TRUE(f);
  EXPECT_EQ(cv::norm(f->color, in->color, cv::NORM_INF), 0.0);            // png is lossless
  EXPECT_LE(cv::norm(f->depth, in->depth, cv::NORM_INF), 0.0005 + 1e-6);  // depth at mm resolution
  EXPECT_EQ(f->depth.at<float>(0, 0), 0.0f);
  dds::ConvertOptions jpeg;
  jpeg.encoding = "jpeg";
  auto j = roundtrip(make_packet<RgbdFrame>(header(1), in), jpeg).as<RgbdFrame>();
  ASSERT_TRUE(j);
  EXPECT_EQ(j->color.size(), in->color.size());
  EXPECT_LT(cv::norm(j->color, in->color, cv::NORM_L1) / (64.0 * 48 * 3), 4.0);  // lossy but close
  EXPECT_GT(cv::norm(j->color, in->color, cv::NORM_L1), 0.0);
}

TEST(DdsConvert, PoseCloudMesh) {
  auto pose =
      roundtrip(make_packet<PoseStamped>(header(2), std::make_shared<const PoseStamped>(make_pose(1.25))))
          .as<PoseStamped>();
  ASSERT_TRUE(pose);
  EXPECT_TRUE(pose->T_world_camera.isApprox(make_pose(1.25).T_world_camera, 1e-12));
  PointCloud cloud;
  cloud.points = {{1, 2, 3}, {4, 5, 6}};
  cloud.colors = {{{1, 2, 3}}, {{200, 100, 50}}};
  cloud.frame = "map";
  auto c = roundtrip(make_packet<PointCloud>(header(3), std::make_shared<const PointCloud>(cloud)))
               .as<PointCloud>();
  ASSERT_TRUE(c);
  ASSERT_EQ(c->points.size(), 2u);
  EXPECT_EQ(c->points[1], Eigen::Vector3f(4, 5, 6));
  EXPECT_TRUE(c->normals.empty());
  EXPECT_EQ(c->colors[1][0], 200);
  EXPECT_EQ(c->frame, "map");
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.triangles = {{0, 1, 2}};
  auto m = roundtrip(make_packet<TriangleMesh>(header(4), std::make_shared<const TriangleMesh>(mesh)))
               .as<TriangleMesh>();
  ASSERT_TRUE(m);
  ASSERT_EQ(m->triangles.size(), 1u);
  EXPECT_EQ(m->triangles[0], Eigen::Vector3i(0, 1, 2));
}

// Whatever hemisphere the quaternion of a rotation matrix lands in, it leaves with
// qw >= 0, like trajectory.txt, and round-trips to the same rotation; consecutive
// 10-degree steps stay continuous (the convention's only jump is at a half turn).
TEST(DdsConvert, QuaternionsLeaveWithNonNegativeW) {
  const auto* c = dds::TypeTable::instance().find_payload("PoseStamped");
  ASSERT_NE(c, nullptr);
  double prev_x = 0, prev_y = 0, prev_z = 0, prev_w = 1;
  for (int deg = 5; deg < 360; deg += 10) {
    PoseStamped p;
    p.T_world_camera =
        Eigen::Isometry3d(Eigen::AngleAxisd(deg * M_PI / 180.0, Eigen::Vector3d(0.3, 0.2, 1).normalized()));
    // Eigen's matrix -> quaternion may land in either hemisphere; force the bad one.
    Eigen::Quaterniond q(p.T_world_camera.rotation());
    if (q.w() > 0) q.coeffs() = -q.coeffs();
    p.T_world_camera.linear() = q.toRotationMatrix();
    auto sample = c->to_idl(make_packet<PoseStamped>(header(1), std::make_shared<const PoseStamped>(p)), {});
    const auto& r = static_cast<const msgs::Pose*>(sample.get())->T_world_camera().rotation_xyzw();
    EXPECT_GE(r[3], 0.0) << deg << " deg";
    if (deg > 5 && deg != 185) {  // continuity of consecutive 10-degree steps
      const double dot = prev_x * r[0] + prev_y * r[1] + prev_z * r[2] + prev_w * r[3];
      EXPECT_GT(dot, 0.9) << deg << " deg";
    }
    prev_x = r[0], prev_y = r[1], prev_z = r[2], prev_w = r[3];
    const Eigen::Quaterniond back(r[3], r[0], r[1], r[2]);
    EXPECT_TRUE(back.toRotationMatrix().isApprox(p.T_world_camera.rotation(), 1e-12)) << deg << " deg";
  }
}

TEST(DdsConvert, BoxMeasurementInMetresOnTheWire) {
  BoxMeasurement box;
  box.object_index = 7;
  box.dims_mm = {210.5, 148.25, 99.0};
  box.colour_refined = true;
  box.top_rms_mm = 0.4;
  box.T_camera_box.translation() = Eigen::Vector3d(0.01, -0.02, 0.2);
  auto out = roundtrip(make_packet<BoxMeasurement>(header(5), std::make_shared<const BoxMeasurement>(box)))
                 .as<BoxMeasurement>();
  ASSERT_TRUE(out);
  EXPECT_TRUE(out->valid());
  EXPECT_EQ(out->object_index, 7);
  EXPECT_NEAR((out->dims_mm - box.dims_mm).norm(), 0.0, 1e-9);
  EXPECT_TRUE(out->T_camera_box.isApprox(box.T_camera_box, 1e-12));
  EXPECT_TRUE(out->colour_refined);
  box.status = BoxStatus::kTouchingBorder;
  box.status_name = box_status_name(box.status);
  box.dims_mm.setZero();
  out = roundtrip(make_packet<BoxMeasurement>(header(6), std::make_shared<const BoxMeasurement>(box)))
            .as<BoxMeasurement>();
  ASSERT_TRUE(out);
  EXPECT_FALSE(out->valid());
  EXPECT_EQ(out->status, BoxStatus::kTouchingBorder);
}

TEST(DdsConvert, TypeTableNamesIdlTypes) {
  EXPECT_EQ(dds::idl_type_of("RgbdFrame"), "rgbdflow::msgs::RgbdImage");
  EXPECT_EQ(dds::idl_type_of("PoseStamped"), "rgbdflow::msgs::Pose");
  EXPECT_EQ(dds::idl_type_of("Keypoints"), "");
  const auto names = dds::idl_type_names();
  for (const char* t :
       {"rgbdflow::msgs::Telemetry", "rgbdflow::msgs::MapUpdate", "rgbdflow::msgs::BoxMeasurement",
        "rgbdflow::msgs::FeatureStats", "rgbdflow::msgs::TrajectorySample", "rgbdflow::msgs::Mesh",
        "rgbdflow::msgs::RegistrationReport", "rgbdflow::msgs::Image"})
    EXPECT_NE(std::find(names.begin(), names.end(), t), names.end()) << t;
}

TEST(DdsConvert, TopicNames) {
  EXPECT_EQ(dds::check_topic_name("rgbdflow/camera/frame"), "");
  EXPECT_NE(dds::check_topic_name(""), "");
  EXPECT_NE(dds::check_topic_name("1abc"), "");
  EXPECT_NE(dds::check_topic_name("a b"), "");
  EXPECT_NE(dds::check_topic_name("a//b"), "");
  EXPECT_NE(dds::check_topic_name("a/"), "");
  EXPECT_NE(dds::check_topic_name("rgbdflow/telemetry"), "");
}

// ---- load-time errors ---------------------------------------------------------------------

TEST(DdsExtension, InvalidTopicNameIsALoadErrorNamingThePort) {
  dds::DdsExtension ext;
  ExtensionContext ctx;
  ctx.options = ext_options();
  try {
    ext.configure(ctx, {request("camera", "frame", "RgbdFrame", "bad topic!")});
    FAIL() << "no error";
  } catch (const GraphError& e) {
    ASSERT_EQ(e.diagnostics().size(), 1u);
    const auto& d = e.diagnostics()[0];
    EXPECT_EQ(d.loc.line, 12);
    EXPECT_EQ(d.loc.col, 7);
    EXPECT_NE(d.message.find("node 'camera' port 'frame'"), std::string::npos) << d.message;
    EXPECT_NE(d.message.find("bad topic!"), std::string::npos) << d.message;
  }
}

TEST(DdsExtension, PortTypeWithoutIdlIsALoadErrorNamingThePort) {
  dds::DdsExtension ext;
  ExtensionContext ctx;
  ctx.options = ext_options();
  try {
    ext.configure(ctx, {request("sift", "keypoints", "Keypoints", "rgbdflow/keypoints"),
                        request("camera", "frame", "RgbdFrame", "rgbdflow/frame", {{"encoding", "gif"}})});
    FAIL() << "no error";
  } catch (const GraphError& e) {
    ASSERT_EQ(e.diagnostics().size(), 2u);
    EXPECT_NE(e.diagnostics()[0].message.find("node 'sift' port 'keypoints'"), std::string::npos);
    EXPECT_NE(e.diagnostics()[0].message.find("'Keypoints' has no DDS IDL type"), std::string::npos)
        << e.diagnostics()[0].message;
    EXPECT_NE(e.diagnostics()[1].message.find("option 'encoding'"), std::string::npos)
        << e.diagnostics()[1].message;
  }
}

// ---- publish / subscribe ------------------------------------------------------------------

TEST(DdsPubSub, WithinOneProcessAcrossTheTransport) {
  dds::ReaderSettings rs;
  rs.depth = 64;
  dds::PacketReader poses(options(), "test/pose", "PoseStamped", rs);
  dds::PacketReader frames(options(), "test/frame", "RgbdFrame", rs);
  dds::DdsExtension ext;
  ExtensionContext ctx;
  ctx.graph_name = "pubsub_test";
  ctx.options = ext_options();
  const auto rq_pose = request("est", "pose", "PoseStamped", "test/pose");
  const auto rq_frame = request("cam", "frame", "RgbdFrame", "test/frame",
                                {{"reliability", "reliable"}, {"queue", "16"}, {"depth", "16"}});
  ext.configure(ctx, {rq_pose, rq_frame});
  ASSERT_TRUE(ext.wait_for_subscribers(1, 10.0)) << "readers did not match";
  ASSERT_TRUE(poses.wait_for_writers(1, 10.0) && frames.wait_for_writers(1, 10.0));  // both sides matched
  auto tap_pose = ext.tap(rq_pose);
  auto tap_frame = ext.tap(rq_frame);
  for (std::uint64_t i = 1; i <= 5; ++i) {
    tap_pose->on_packet(
        make_packet<PoseStamped>(header(i), std::make_shared<const PoseStamped>(make_pose(0.1 * i))));
    tap_frame->on_packet(
        make_packet<RgbdFrame>(header(i), std::make_shared<const RgbdFrame>(make_frame(160, 120, i))));
  }
  std::vector<std::uint64_t> pose_seqs, frame_seqs;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while ((pose_seqs.size() < 5 || frame_seqs.size() < 5) && std::chrono::steady_clock::now() < deadline) {
    if (auto p = poses.take(0.01)) {
      pose_seqs.push_back(p->header().seq);
      EXPECT_NEAR(p->as<PoseStamped>()->T_world_camera.translation().x(), 0.1 * p->header().seq, 1e-12);
    }
    if (auto f = frames.take(0.01)) {
      frame_seqs.push_back(f->header().seq);
      auto fr = f->as<RgbdFrame>();
      EXPECT_EQ(fr->color.cols, 160);
      EXPECT_EQ(fr->index, f->header().seq);
      EXPECT_EQ(f->header().stamp_ns, static_cast<std::int64_t>(f->header().seq) * 33'000'000);
    }
  }
  EXPECT_EQ(pose_seqs, (std::vector<std::uint64_t>{1, 2, 3, 4, 5}));
  EXPECT_EQ(frame_seqs, (std::vector<std::uint64_t>{1, 2, 3, 4, 5}));
  ext.on_stop();  // writes the end-of-stream markers
  for (int i = 0; i < 200 && !poses.end_of_stream(); ++i) poses.take(0.01);
  EXPECT_TRUE(poses.end_of_stream());
  for (const auto& s : ext.stats()) {
    EXPECT_EQ(s.published, 5u) << s.topic;
    EXPECT_EQ(s.dropped_queue_full, 0u) << s.topic;
  }
}

TEST(DdsPubSub, PlainFastDdsWriterInAnotherProcess) {
  dds::ReaderSettings rs;
  rs.depth = 64;
  dds::PacketReader poses(options(), "test/raw_pose", "PoseStamped", rs);
  dds::test::Child peer(
      {kPeer, "raw-pub", std::to_string(dds::test::unique_domain()), "test/raw_pose", "10"});
  ASSERT_TRUE(peer.started());
  std::vector<std::uint64_t> seqs;
  const auto deadline = std::chrono::steady_clock::now() + 15s;
  while (!poses.end_of_stream() && std::chrono::steady_clock::now() < deadline) {
    if (auto p = poses.take(0.05)) {
      seqs.push_back(p->header().seq);
      EXPECT_NEAR(p->as<PoseStamped>()->T_world_camera.translation().x(), 0.5 * p->header().seq, 1e-12);
    }
  }
  EXPECT_TRUE(poses.end_of_stream());
  EXPECT_EQ(seqs.size(), 10u);
  EXPECT_EQ(peer.wait_exit(10), 0);
}

TEST(DdsPubSub, SubscriberInAnotherProcess) {
  const std::string domain = std::to_string(dds::test::unique_domain());
  dds::test::Child peer({kPeer, "sub", domain, "test/xframe", "RgbdFrame", "20"});
  ASSERT_TRUE(peer.started());
  dds::DdsExtension ext;
  ExtensionContext ctx;
  ctx.options = ext_options();
  ctx.options["wait_for_subscribers"] = "1";
  const auto rq = request("cam", "frame", "RgbdFrame", "test/xframe",
                          {{"reliability", "reliable"}, {"queue", "32"}, {"depth", "32"}});
  ext.configure(ctx, {rq});  // waits for the peer's reader
  ASSERT_TRUE(peer.wait_for("matched", 15));
  auto tap = ext.tap(rq);
  for (std::uint64_t i = 1; i <= 20; ++i)
    tap->on_packet(
        make_packet<RgbdFrame>(header(i), std::make_shared<const RgbdFrame>(make_frame(320, 240, i))));
  ext.on_stop();
  std::string line;
  int received = 0;
  std::uint64_t last = 0;
  while (peer.read_line(line, 15)) {
    if (line.rfind("recv ", 0) == 0) {
      ++received;
      std::uint64_t seq = std::stoull(line.substr(line.find("seq=") + 4));
      EXPECT_GT(seq, last);
      last = seq;
      EXPECT_NE(line.find("frame 320x240 index=" + std::to_string(seq)), std::string::npos) << line;
    } else if (line.rfind("eos", 0) == 0) {
      break;
    }
  }
  EXPECT_EQ(line, "eos received=20");
  EXPECT_EQ(received, 20);
  EXPECT_EQ(peer.wait_exit(10), 0);
}

/// FNV-1a 64 of a continuous image's bytes (dds_peer raw-sub prints the same).
static unsigned long long fnv1a(const cv::Mat& m) {
  unsigned long long h = 1469598103934665603ULL;
  const auto* p = m.ptr<std::uint8_t>();
  for (std::size_t i = 0; i < m.total() * m.elemSize(); ++i) h = (h ^ p[i]) * 1099511628211ULL;
  return h;
}

// The writer thread serialises RgbdFrames with the direct type (straight from cv::Mat);
// a subscriber built only from the fastddsgen type of Image.idl reads the same pixels.
TEST(DdsPubSub, FastddsgenSubscriberInAnotherProcessReadsTheDirectWriter) {
  const std::string domain = std::to_string(dds::test::unique_domain());
  dds::test::Child peer({kPeer, "raw-sub", domain, "test/gframe", "20"});
  ASSERT_TRUE(peer.started());
  dds::DdsExtension ext;
  ExtensionContext ctx;
  ctx.options = ext_options();
  ctx.options["wait_for_subscribers"] = "1";
  const auto rq = request("cam", "frame", "RgbdFrame", "test/gframe",
                          {{"reliability", "reliable"}, {"queue", "8"}, {"depth", "8"}});
  ext.configure(ctx, {rq});
  ASSERT_TRUE(peer.wait_for("matched", 15));
  auto tap = ext.tap(rq);
  std::vector<std::string> expected;
  for (std::uint64_t i = 1; i <= 4; ++i) {
    auto f = std::make_shared<RgbdFrame>(make_frame(200, 150, i));
    cv::randu(f->depth, 0.3, 4.0);
    f->source = "src" + std::to_string(i);
    expected.push_back("recv seq=" + std::to_string(i) + " index=" + std::to_string(i) +
                       " color=200x150:bgr8:" + std::to_string(fnv1a(f->color)) +
                       " depth=200x150:32FC1:" + std::to_string(fnv1a(f->depth)) + " source=" + f->source);
    tap->on_packet(make_packet<RgbdFrame>(header(i), std::shared_ptr<const RgbdFrame>(std::move(f))));
  }
  ext.on_stop();
  std::vector<std::string> got;
  std::string line;
  while (peer.read_line(line, 15)) {
    if (line.rfind("recv ", 0) == 0) got.push_back(line);
    if (line.rfind("eos", 0) == 0 || line.rfind("timeout", 0) == 0) break;
  }
  EXPECT_EQ(got, expected);
  EXPECT_EQ(line, "eos received=4");
  EXPECT_EQ(peer.wait_exit(10), 0);
}

TEST(DdsPubSub, KilledSubscriberDoesNotStallThePublisher) {
  const std::string domain = std::to_string(dds::test::unique_domain());
  dds::test::Child peer({kPeer, "sub", domain, "test/kframe", "RgbdFrame", "30"});
  ASSERT_TRUE(peer.started());
  dds::DdsExtension ext;
  ExtensionContext ctx;
  ctx.options = ext_options();
  ctx.options["wait_for_subscribers"] = "1";
  const auto rq =
      request("cam", "frame", "RgbdFrame", "test/kframe", {{"reliability", "reliable"}, {"depth", "4"}});
  ext.configure(ctx, {rq});
  ASSERT_TRUE(peer.wait_for("matched", 15));
  auto tap = ext.tap(rq);
  auto frame = std::make_shared<const RgbdFrame>(make_frame(640, 480, 0));
  double worst_tap_ms = 0;
  std::vector<double> tap_ms;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::uint64_t i = 1; i <= 300; ++i) {
    if (i == 50) peer.kill_now();  // reliable reader vanishes without a goodbye
    const auto a = std::chrono::steady_clock::now();
    tap->on_packet(make_packet<RgbdFrame>(header(i), frame));
    tap_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
    worst_tap_ms = std::max(worst_tap_ms, tap_ms.back());
    std::this_thread::sleep_for(2ms);  // a 500 Hz source
  }
  const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // The writer thread may still be writing the last packet (neither published nor
  // dropped yet): wait until the accounting is complete, 5 s at most.
  auto s = ext.stats().at(0);
  for (int k = 0; k < 500 && s.offered != s.published + s.dropped_queue_full + s.errors; ++k) {
    std::this_thread::sleep_for(10ms);
    s = ext.stats().at(0);
  }
  EXPECT_EQ(s.offered, 300u);
  std::sort(tap_ms.begin(), tap_ms.end());
  EXPECT_LT(tap_ms[tap_ms.size() / 2], 1.0);  // a tap only queues a shared pointer
  EXPECT_LT(worst_tap_ms,
            150.0);  // a write blocked on the dead reader would take >= 200 ms (loaded CI: slack)
  EXPECT_LT(total_s, 300 * 0.002 + 2.0);
  EXPECT_GT(s.published, 50u);  // kept writing after the kill
  EXPECT_EQ(s.offered, s.published + s.dropped_queue_full + s.errors + 0u * s.subscribers);
}

// ---- telemetry and echo -------------------------------------------------------------------

namespace {
MetricsSnapshot fake_snapshot(double elapsed) {
  MetricsSnapshot m;
  m.graph = "telemetry_test";
  m.elapsed_s = elapsed;
  NodeMetrics n;
  n.name = "camera";
  n.type = "synthetic_rgbd";
  n.state = NodeState::kRunning;
  n.rate_hz = 30;
  n.proc_p50_ms = 1.5;
  n.proc_p99_ms = 4.25;
  n.steps = 90;
  n.messages_out = 90;
  m.nodes.push_back(n);
  n.name = "sift";
  n.type = "sift";
  n.messages_in = 88;
  m.nodes.push_back(n);
  EdgeMetrics e;
  e.from = "camera.frame";
  e.to = "sift.frame";
  e.depth = 2;
  e.capacity = 4;
  e.dropped_full = 3;
  e.latency_p50_ms = 0.5;
  e.latency_p99_ms = 2.0;
  e.lag_ms = 41.5;
  e.lag_p99_ms = 60.0;
  m.lag_ms = 41.5;
  m.edges.push_back(e);
  return m;
}

std::map<std::string, std::string> fields(const std::string& line) {
  std::map<std::string, std::string> out;
  std::istringstream is(line);
  std::string tok;
  is >> tok;
  out["kind"] = tok;
  while (is >> tok) {
    const auto eq = tok.find('=');
    if (eq != std::string::npos) out[tok.substr(0, eq)] = tok.substr(eq + 1);
  }
  return out;
}
}  // namespace

TEST(DdsTelemetry, MonitorSeesEveryNodeAndEdge) {
  std::mutex m;
  std::vector<dds::TelemetryRecord> records;
  dds::TelemetrySubscriber sub(options(), [&](const dds::TelemetryRecord& r) {
    std::lock_guard<std::mutex> lock(m);
    records.push_back(r);
  });
  dds::DdsExtension ext;
  ExtensionContext ctx;
  ctx.graph_name = "telemetry_test";
  ctx.options = ext_options();
  ext.configure(ctx, {request("est", "pose", "PoseStamped", "test/tpose")});
  std::this_thread::sleep_for(1s);  // telemetry is reliable; matching takes a moment
  for (int i = 1; i <= 3; ++i) {
    ext.on_metrics(fake_snapshot(i));
    std::this_thread::sleep_for(100ms);
  }
  ext.on_stop();
  std::this_thread::sleep_for(300ms);
  std::lock_guard<std::mutex> lock(m);
  ASSERT_GE(records.size(), 3u);
  const auto& r = records.back();
  EXPECT_EQ(r.graph, "telemetry_test");
  EXPECT_EQ(r.pid, static_cast<int>(getpid()));
  EXPECT_TRUE(r.end_of_stream);
  const auto lines = dds::format_lines(records[1]);
  ASSERT_EQ(lines.size(), 4u);  // 2 nodes, 1 edge, 1 topic
  auto node = fields(lines[0]);
  EXPECT_EQ(node["kind"], "node");
  EXPECT_EQ(node["name"], "camera");
  EXPECT_EQ(node["state"], "running");
  EXPECT_EQ(std::stod(node["rate_hz"]), 30.0);
  EXPECT_EQ(std::stod(node["p99_ms"]), 4.25);
  auto edge = fields(lines[2]);
  EXPECT_EQ(edge["kind"], "edge");
  EXPECT_EQ(edge["from"], "camera.frame");
  EXPECT_EQ(edge["drops_full"], "3");
  EXPECT_EQ(edge["depth"], "2");
  EXPECT_EQ(std::stod(edge["lag_ms"]), 41.5);
  EXPECT_EQ(std::stod(edge["lag_p99_ms"]), 60.0);
  EXPECT_EQ(records[1].lag_ms, 41.5);
  auto topic = fields(lines[3]);
  EXPECT_EQ(topic["topic"], "test/tpose");
  EXPECT_NE(dds::format_table(records).find("sift"), std::string::npos);
  EXPECT_GT(ext.telemetry_cpu_s(), 0.0);
}

TEST(DdsEcho, DiscoversTheTypeFromTheWriter) {
  std::mutex m;
  std::vector<std::string> lines;
  dds::TopicEcho echo(options(), "test/echo_pose", [&](const std::string& l) {
    std::lock_guard<std::mutex> lock(m);
    lines.push_back(l);
  });
  dds::DdsExtension ext;
  ExtensionContext ctx;
  ctx.options = ext_options();
  ctx.options["telemetry"] = "off";
  const auto rq = request("est", "pose", "PoseStamped", "test/echo_pose",
                          {{"durability", "transient_local"}, {"depth", "8"}});
  ext.configure(ctx, {rq});
  auto tap = ext.tap(rq);
  for (std::uint64_t i = 1; i <= 3; ++i)
    tap->on_packet(
        make_packet<PoseStamped>(header(i), std::make_shared<const PoseStamped>(make_pose(1.0 * i))));
  for (int i = 0; i < 500; ++i) {
    {
      std::lock_guard<std::mutex> lock(m);
      if (lines.size() >= 3) break;
    }
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(echo.type_name(), "rgbdflow::msgs::Pose");
  std::lock_guard<std::mutex> lock(m);
  ASSERT_GE(lines.size(), 3u);
  EXPECT_NE(lines[0].find("seq=1 "), std::string::npos) << lines[0];
  EXPECT_NE(lines[2].find("t=[3.0000 2.0000 3.0000]"), std::string::npos) << lines[2];
}

// ---- profile file -------------------------------------------------------------------------

TEST(DdsProfile, XmlProfileSelectsTheTransport) {
  const std::string profile = std::string(DDS_PROFILE_DIR) + "/loopback.xml";
  dds::ReaderSettings rs;
  rs.depth = 16;
  dds::PacketReader poses(options(), "test/profile_pose", "PoseStamped", rs);  // built-in loopback
  dds::DdsExtension ext;
  ExtensionContext ctx;
  ctx.options = ext_options();
  ctx.options["profile"] = profile;  // transport from the XML file
  ctx.options["profile_name"] = "rgbdflow_loopback";
  ctx.options["telemetry"] = "off";
  const auto rq = request("est", "pose", "PoseStamped", "test/profile_pose");
  ext.configure(ctx, {rq});
  ASSERT_TRUE(ext.wait_for_subscribers(1, 10.0));
  ASSERT_TRUE(poses.wait_for_writers(1, 10.0));
  ext.tap(rq)->on_packet(
      make_packet<PoseStamped>(header(9), std::make_shared<const PoseStamped>(make_pose(9))));
  std::optional<Packet> p;
  for (int i = 0; i < 100 && !p; ++i) p = poses.take(0.05);
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->header().seq, 9u);
}

TEST(DdsProfile, MissingProfileFileIsAnErrorAtTheExtension) {
  dds::DdsExtension ext;
  ExtensionContext ctx;
  ctx.loc = {"graph.yaml", 3, 3};
  ctx.options = ext_options();
  ctx.options["profile"] = "/nonexistent/profile.xml";
  try {
    ext.configure(ctx, {request("est", "pose", "PoseStamped", "test/p")});
    FAIL() << "no error";
  } catch (const GraphError& e) {
    ASSERT_EQ(e.diagnostics().size(), 1u);
    EXPECT_EQ(e.diagnostics()[0].loc.line, 3);
    EXPECT_NE(e.diagnostics()[0].message.find("/nonexistent/profile.xml"), std::string::npos)
        << e.diagnostics()[0].message;
  }
}
