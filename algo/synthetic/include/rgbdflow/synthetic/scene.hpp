// Analytic scenes of the synthetic RGB-D dataset: rooms, corridors and a box
// production line made of textured rectangles, with their camera trajectories and
// exact geometry queries (distance to the true surfaces, surface samples) for
// ground-truth metrics such as Chamfer distances.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rgbdflow::synth {

enum class SceneKind { kRoom, kCorridor, kBoxes };

/// "room" | "corridor" | "boxes"; throws std::invalid_argument otherwise.
SceneKind parse_scene_kind(const std::string& name);
const char* scene_kind_name(SceneKind kind);

/// Surface appearance: albedo = bgr * (1 - contrast + 2 contrast p) * tint, where p is
/// the procedural pattern in [0, 1] and tint a low-frequency colour variation.
struct Material {
  Eigen::Vector3f bgr{0.7f, 0.7f, 0.7f};  ///< base colour, [0, 1]
  float contrast = 0.8f;                  ///< weight of the pattern, [0, 1]
  float texel_m = 0.003f;                 ///< size of one pattern texel [m]
  float tint = 0.3f;                      ///< strength of the colour variation, [0, 1]
};

/// A planar rectangle, seen only from the side its normal points to. Its texture is
/// anchored to (axis_u, axis_v) coordinates, so every view sees the same surface.
struct Face {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();          ///< world [m]
  Eigen::Vector3d axis_u = Eigen::Vector3d::UnitX();         ///< unit, in the plane
  Eigen::Vector3d axis_v = Eigen::Vector3d::UnitY();         ///< unit, in the plane
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();         ///< axis_u x axis_v, towards the viewer
  double half_u = 0.5;                                       ///< [m]
  double half_v = 0.5;                                       ///< [m]
  int material = 0;                                          ///< index into Scene::materials
  int object = -1;                                           ///< box id for moving boxes, -1 static
  Eigen::Vector2f texture_offset = Eigen::Vector2f::Zero();  ///< [texels], decorrelates faces
};

struct Scene {
  std::vector<Face> faces;
  std::vector<Material> materials;
};

/// Appends the six faces of an oriented box. `inside`: a shell seen from within
/// (walls of a room), normals point inwards. `texture_seed` decorrelates its faces.
void add_box(Scene& scene, const Eigen::Isometry3d& T_world_box, const Eigen::Vector3d& size_m, int material,
             bool inside, std::uint32_t texture_seed, int object = -1);

/// Exact Euclidean distance from a world point to the nearest face [m].
double distance_to_surface(const Scene& scene, const Eigen::Vector3d& p_world);

/// Points on every face on a regular grid of about `spacing_m` (cell centres).
/// Includes surfaces no camera sees (box bottoms on the floor); use
/// sample_visible_surface() for completeness metrics against what was observed.
std::vector<Eigen::Vector3d> sample_surface(const Scene& scene, double spacing_m);

/// What the production line places in one cycle.
enum class BoxEvent {
  kSingle,  ///< one box
  kPair,    ///< two boxes side by side at once
  kBorder,  ///< one box across the border of the depth image
  kNonBox,  ///< an L-shaped object (a box with a block on one half): not a cuboid
};

/// A box of the production line at one frame.
struct BoxState {
  int id = 0;    ///< index of the cycle (event) in the sequence
  int part = 0;  ///< 0, or 1 for the second box of a pair
  BoxEvent event = BoxEvent::kSingle;
  bool is_box = true;  ///< false: the non-box object (size and pose of its bounding box)
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();               ///< length >= width (x, y), height (z)
  Eigen::Isometry3d T_world_box = Eigen::Isometry3d::Identity();  ///< centre, z up
  bool stationary = false;                                        ///< held still on the platform this frame
};

struct SequenceOptions {
  SceneKind kind = SceneKind::kRoom;
  int frames = -1;               ///< -1: scene default (room 240, corridor 300, boxes 600)
  std::uint64_t seed = 1;        ///< box sizes and placements
  double camera_height_m = 0.3;  ///< boxes: camera above the platform [m]
  int box_empty_frames = 10;     ///< boxes: empty platform before each box
  int box_move_frames = 10;      ///< boxes: frames to slide in, and to slide out
  int box_still_frames = 30;     ///< boxes: frames held still
  /// boxes: false: one box per cycle; true: cycles of single, pair, single, border,
  /// single, non-box (the bad inputs a dimensioner must flag).
  bool box_mixed = false;
};

/// A scene with its trajectory (and, for boxes, its moving objects), frame by frame.
/// World frame: z up, metres. Camera frame: x right, y down, z forward (the depth camera).
class Sequence {
 public:
  explicit Sequence(const SequenceOptions& options);

  [[nodiscard]] SceneKind kind() const { return options_.kind; }
  [[nodiscard]] int frames() const { return frames_; }
  [[nodiscard]] static int default_frames(SceneKind kind);
  /// Exact pose of the depth camera at frame i (camera -> world).
  [[nodiscard]] Eigen::Isometry3d T_world_camera(int i) const;
  /// Geometry without the moving boxes.
  [[nodiscard]] const Scene& static_scene() const { return static_; }
  /// Geometry at frame i (static scene plus the boxes present at i).
  [[nodiscard]] Scene scene_at(int i) const;
  /// Boxes present at frame i (none, one, or two for a pair).
  [[nodiscard]] std::vector<BoxState> boxes_at(int i) const;
  /// Boxes: the platform's top plane (n, d) with n.p + d = 0, n up; zero otherwise.
  [[nodiscard]] Eigen::Vector4d platform_plane() const { return platform_; }
  /// Boxes: frames per box (empty + in + still + out).
  [[nodiscard]] int box_cycle_frames() const;

 private:
  [[nodiscard]] BoxEvent event_of(int cycle) const;
  [[nodiscard]] std::vector<BoxState> box_states(int cycle, int phase_frame) const;
  SequenceOptions options_;
  int frames_ = 0;
  Scene static_;
  Eigen::Vector4d platform_ = Eigen::Vector4d::Zero();
  int box_material_ = 0;
};

/// 64-bit mixing hash (splitmix64 finaliser); the basis of every seeded effect.
inline std::uint64_t mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
/// Uniform in [0, 1) from a hash of (seed, a, b).
inline double hash_uniform(std::uint64_t seed, std::uint64_t a, std::uint64_t b = 0) {
  const std::uint64_t h = mix64(mix64(mix64(seed) ^ a) ^ (b * 0xD6E8FEB86659FD93ull));
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

}  // namespace rgbdflow::synth
