// The fused frames of a stream kept compact in memory, so that the map can be fused
// again at end of stream at poses that arrived later (a pose graph's final
// trajectory): depth as 16-bit integers of 0.2 mm (TUM's 1/5000 m: lossless for TUM
// PNGs; 13.1 m at most), losslessly compressed (depth_codec.hpp, or PNG) or raw; colour as an in-memory JPEG,
// PNG or raw BGR (cv::imencode). The store stops at a byte budget: the first frame that
// does not fit is refused and so is every later one (a re-integration without them
// would leave holes), each counted.
//
//   FrameStore store({.budget_bytes = 1 << 30});
//   store.add(seq, obs);                  // false: over budget (store.refused())
//   for (std::size_t i = 0; i < store.size(); ++i) volume.integrate(store.observation(i, T_world_camera));
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "rgbdflow/tsdf/tsdf_volume.hpp"

namespace rgbdflow::vdb {

enum class DepthStorage {
  kZstd,    ///< row differences + Zstandard (lossless, depth_codec.hpp)
  kJpegLs,  ///< JPEG-LS through CharLS (lossless, depth_codec.hpp)
  kPng,     ///< 16-bit PNG (lossless, zlib level 1, run-length strategy)
  kRaw,     ///< 16-bit raw
};
enum class ColorStorage {
  kJpeg,  ///< JPEG, quality FrameStoreOptions::jpeg_quality (lossy)
  kPng,   ///< PNG (lossless)
  kRaw,   ///< raw BGR
  kNone,  ///< colour not kept (re-fused frames carry no colour)
};

struct FrameStoreOptions {
  std::int64_t budget_bytes = std::int64_t{1} << 30;  ///< encoded bytes kept at most
  DepthStorage depth = DepthStorage::kZstd;
  ColorStorage color = ColorStorage::kJpeg;
  int jpeg_quality = 95;  ///< [0, 100]
};

/// Depth unit of the store [m] and the largest depth it holds.
inline constexpr double kStoreDepthUnitM = 1.0 / 5000.0;
inline constexpr double kStoreDepthMaxM = 65535 * kStoreDepthUnitM;

class FrameStore {
 public:
  explicit FrameStore(const FrameStoreOptions& options) : opt_(options) {}

  /// Keeps the frame of `seq` (its depth, colour, cameras, extrinsics and score; its
  /// pose is given again at observation()). False when it does not fit the budget, or
  /// an earlier one did not (then nothing is kept any more and the store is emptied).
  bool add(std::uint64_t seq, const DepthObservation& obs);

  /// Counts `bytes` kept elsewhere against the budget (e.g. far-field depth maps); false,
  /// with the same overflow as add(), when they do not fit.
  bool charge(std::int64_t bytes);

  [[nodiscard]] std::size_t size() const { return frames_.size(); }
  [[nodiscard]] std::uint64_t seq(std::size_t i) const { return frames_[i].seq; }
  /// The i-th frame decoded, at T_world_camera.
  [[nodiscard]] DepthObservation observation(std::size_t i, const Eigen::Isometry3d& T_world_camera) const;

  [[nodiscard]] std::int64_t bytes() const { return bytes_; }        ///< encoded bytes kept
  [[nodiscard]] std::int64_t refused() const { return refused_; }    ///< frames over the budget
  [[nodiscard]] std::int64_t released() const { return released_; }  ///< kept, then let go at the overflow
  [[nodiscard]] bool overflowed() const { return refused_ > 0; }
  [[nodiscard]] std::int64_t bytes_at_overflow() const { return bytes_at_overflow_; }
  [[nodiscard]] const FrameStoreOptions& options() const { return opt_; }

 private:
  struct Frame {
    std::uint64_t seq = 0;
    std::vector<std::uint8_t> depth, color;  ///< encoded
    cv::Size depth_size, color_size;
    PinholeCamera depth_camera, color_camera;
    Eigen::Isometry3d T_color_depth = Eigen::Isometry3d::Identity();
    std::optional<double> score;
  };
  FrameStoreOptions opt_;
  bool overflow(std::int64_t bytes);  ///< true (and everything let go) when bytes do not fit
  std::vector<Frame> frames_;
  std::int64_t bytes_ = 0, refused_ = 0, released_ = 0, bytes_at_overflow_ = 0;
};

}  // namespace rgbdflow::vdb
