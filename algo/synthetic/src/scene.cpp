// Scene builders (room, corridor, boxes), trajectories and exact geometry queries.
#include "rgbdflow/synthetic/scene.hpp"
#include "rgbdflow/types/pose.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rgbdflow::synth {

namespace {

constexpr double kPi = 3.14159265358979323846;

Material material(float b, float g, float r, float contrast, float texel_m = 0.003f, float tint = 0.3f) {
  Material m;
  m.bgr = {b, g, r};
  m.contrast = contrast;
  m.texel_m = texel_m;
  m.tint = tint;
  return m;
}

Eigen::Isometry3d at(double x, double y, double z, double yaw = 0.0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

void box(Scene& s, double x, double y, double z, double sx, double sy, double sz, int mat, std::uint32_t seed,
         double yaw = 0.0) {
  add_box(s, at(x, y, z, yaw), Eigen::Vector3d(sx, sy, sz), mat, false, seed);
}

Scene build_room() {
  Scene s;
  enum { kWall, kFloor, kCeiling, kWood, kChair, kCabinet, kBoard, kDoor, kPoster, kShelf };
  s.materials = {
      material(0.70f, 0.80f, 0.86f, 0.75f),                // wall
      material(0.55f, 0.45f, 0.40f, 0.85f, 0.002f),        // carpet
      material(0.88f, 0.88f, 0.88f, 0.65f),                // ceiling
      material(0.30f, 0.45f, 0.65f, 0.80f, 0.002f),        // table wood
      material(0.60f, 0.32f, 0.22f, 0.80f, 0.002f),        // chairs
      material(0.60f, 0.60f, 0.62f, 0.75f),                // cabinet
      material(0.92f, 0.92f, 0.92f, 0.90f, 0.002f),        // whiteboard with drawings
      material(0.22f, 0.35f, 0.50f, 0.80f),                // door
      material(0.40f, 0.50f, 0.80f, 1.00f, 0.002f, 0.8f),  // posters
      material(0.35f, 0.40f, 0.45f, 0.90f, 0.002f, 0.6f),  // book shelf
  };
  std::uint32_t seed = 100;
  // 7 x 5.2 x 2.7 m room; the camera sweeps along one long side of a 3.2 x 1.2 m table.
  add_box(s, at(0, 0, 1.35), {7.0, 5.2, 2.7}, kWall, true, seed++);
  // The shell's floor and ceiling faces are its -z / +z faces: give them their materials.
  for (auto& f : s.faces) {
    if (f.normal.z() > 0.5) f.material = kFloor;
    if (f.normal.z() < -0.5) f.material = kCeiling;
  }
  // Table: top, legs.
  box(s, 0, 0, 0.72, 3.2, 1.2, 0.04, kWood, seed++);
  for (double lx : {-1.5, 1.5})
    for (double ly : {-0.5, 0.5}) box(s, lx, ly, 0.35, 0.06, 0.06, 0.70, kWood, seed++);
  // Objects on the table.
  box(s, 0.3, 0.2, 0.75, 0.35, 0.25, 0.02, kCabinet, seed++, 0.2);
  box(s, -0.8, -0.15, 0.78, 0.21, 0.30, 0.08, kPoster, seed++, -0.3);
  box(s, 1.0, -0.25, 0.815, 0.15, 0.15, 0.15, kShelf, seed++, 0.5);
  box(s, -0.2, -0.35, 0.79, 0.3, 0.1, 0.1, kBoard, seed++, 0.1);
  // Chairs around the table: seat, pedestal, back (away from the table).
  struct Chair {
    double x, y, yaw;
  };
  const Chair chairs[] = {{-1.0, -0.9, 0.0},      {0.0, -0.95, 0.1},         {1.0, -0.9, -0.1},
                          {-1.0, 0.9, kPi},       {0.0, 0.9, kPi - 0.15},    {1.0, 0.95, kPi + 0.1},
                          {-1.95, 0.0, -kPi / 2}, {1.95, 0.0, kPi / 2 + 0.1}};
  for (const auto& c : chairs) {
    box(s, c.x, c.y, 0.45, 0.46, 0.46, 0.06, kChair, seed++, c.yaw);
    box(s, c.x, c.y, 0.21, 0.06, 0.06, 0.42, kCabinet, seed++, c.yaw);
    const Eigen::Vector3d back = at(c.x, c.y, 0.0, c.yaw) * Eigen::Vector3d(0.0, -0.21, 0.76);
    box(s, back.x(), back.y(), back.z(), 0.46, 0.05, 0.55, kChair, seed++, c.yaw);
  }
  // Furniture and things on the walls.
  box(s, 3.25, -1.4, 0.45, 0.45, 1.4, 0.9, kCabinet, seed++);
  box(s, -3.49, 0.0, 1.4, 0.02, 2.0, 1.1, kBoard, seed++);
  box(s, 1.8, 2.585, 1.025, 0.95, 0.03, 2.05, kDoor, seed++);
  box(s, -1.5, 2.59, 1.5, 0.7, 0.02, 0.5, kPoster, seed++);
  box(s, 0.3, 2.59, 1.6, 0.7, 0.02, 0.5, kPoster, seed++);
  box(s, 2.0, -2.59, 1.4, 0.5, 0.02, 0.7, kPoster, seed++);
  box(s, -2.0, 2.4, 1.0, 1.2, 0.4, 2.0, kShelf, seed++);
  box(s, 3.49, 1.2, 1.5, 0.02, 0.8, 0.6, kPoster, seed++);
  box(s, -2.9, -2.2, 0.5, 0.8, 0.6, 1.0, kCabinet, seed++, 0.3);
  box(s, 2.45, -0.3, 0.95, 0.75, 0.06, 1.9, kBoard, seed++, -0.4);  // flip chart
  box(s, -2.55, 0.6, 0.7, 0.45, 0.45, 1.4, kShelf, seed++, 0.2);    // plant stand
  return s;
}

Scene build_corridor() {
  Scene s;
  enum { kWall, kFloor, kCeiling, kDoor, kPillar, kPoster, kLight, kBench };
  s.materials = {
      material(0.72f, 0.82f, 0.76f, 0.75f),                // wall
      material(0.50f, 0.52f, 0.55f, 0.85f, 0.002f),        // lino floor
      material(0.88f, 0.88f, 0.88f, 0.65f),                // ceiling
      material(0.22f, 0.35f, 0.50f, 0.80f),                // doors
      material(0.60f, 0.62f, 0.62f, 0.80f),                // pillars
      material(0.40f, 0.50f, 0.80f, 1.00f, 0.002f, 0.8f),  // posters
      material(0.95f, 0.97f, 0.97f, 0.30f),                // ceiling lights
      material(0.25f, 0.30f, 0.55f, 0.85f, 0.002f),        // bench, cabinets
  };
  std::uint32_t seed = 300;
  add_box(s, at(14.0, 0, 1.3), {34.0, 2.2, 2.6}, kWall, true, seed++);
  for (auto& f : s.faces) {
    if (f.normal.z() > 0.5) f.material = kFloor;
    if (f.normal.z() < -0.5) f.material = kCeiling;
  }
  int k = 0;
  for (double x = 1.0; x < 30.0; x += 3.5, ++k) {
    const double side = (k % 2 == 0) ? 1.0 : -1.0;
    box(s, x, side * 1.08, 1.025, 0.9, 0.04, 2.05, kDoor, seed++);
    box(s, x + 1.75, -side * 1.09, 1.5, 0.6, 0.02, 0.8, kPoster, seed++);
  }
  for (double x = 2.5; x < 30.0; x += 5.0) {
    box(s, x, 1.0, 1.3, 0.35, 0.2, 2.6, kPillar, seed++);
    box(s, x, -1.0, 1.3, 0.35, 0.2, 2.6, kPillar, seed++);
  }
  for (double x = 0.0; x < 30.0; x += 2.5) box(s, x, 0.0, 2.58, 0.6, 0.3, 0.04, kLight, seed++);
  box(s, 12.0, -0.88, 0.225, 1.5, 0.4, 0.45, kBench, seed++);
  box(s, 20.0, 0.87, 0.5, 0.8, 0.45, 1.0, kBench, seed++);
  box(s, 7.0, 0.95, 0.9, 0.3, 0.25, 0.4, kPoster, seed++);
  box(s, 31.0 - 0.01, 0.0, 1.3, 0.02, 1.4, 1.0, kPoster, seed++);
  return s;
}

}  // namespace

SceneKind parse_scene_kind(const std::string& name) {
  if (name == "room") return SceneKind::kRoom;
  if (name == "corridor") return SceneKind::kCorridor;
  if (name == "boxes") return SceneKind::kBoxes;
  throw std::invalid_argument("unknown synthetic scene '" + name + "' (expected room, corridor or boxes)");
}

const char* scene_kind_name(SceneKind kind) {
  switch (kind) {
    case SceneKind::kRoom:
      return "room";
    case SceneKind::kCorridor:
      return "corridor";
    case SceneKind::kBoxes:
      return "boxes";
  }
  return "?";
}

void add_box(Scene& scene, const Eigen::Isometry3d& T_world_box, const Eigen::Vector3d& size_m, int material,
             bool inside, std::uint32_t texture_seed, int object) {
  const Eigen::Matrix3d R = T_world_box.linear();
  const Eigen::Vector3d h = 0.5 * size_m;
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign = -1; sign <= 1; sign += 2) {
      const int a1 = (axis + 1) % 3;
      const int a2 = (axis + 2) % 3;
      Face f;
      const Eigen::Vector3d outward = sign * R.col(axis);
      f.center = T_world_box.translation() + sign * h[axis] * R.col(axis);
      f.normal = inside ? Eigen::Vector3d(-outward) : outward;
      // u x v = normal: (a1, a2) is right-handed with +axis; flip u otherwise.
      f.axis_v = R.col(a2);
      f.axis_u = f.normal.dot(R.col(axis)) > 0 ? Eigen::Vector3d(R.col(a1)) : Eigen::Vector3d(-R.col(a1));
      f.half_u = h[a1];
      f.half_v = h[a2];
      f.material = material;
      f.object = object;
      const std::uint64_t key =
          mix64(texture_seed * 6ull + static_cast<std::uint64_t>(axis * 2 + (sign + 1) / 2));
      f.texture_offset =
          Eigen::Vector2f(static_cast<float>(key & 0xFFFFF), static_cast<float>((key >> 20) & 0xFFFFF));
      scene.faces.push_back(f);
    }
  }
}

double distance_to_surface(const Scene& scene, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& f : scene.faces) {
    const Eigen::Vector3d q = p - f.center;
    const double du = std::max(std::abs(q.dot(f.axis_u)) - f.half_u, 0.0);
    const double dv = std::max(std::abs(q.dot(f.axis_v)) - f.half_v, 0.0);
    const double dn = q.dot(f.normal);
    best = std::min(best, du * du + dv * dv + dn * dn);
  }
  return std::sqrt(best);
}

std::vector<Eigen::Vector3d> sample_surface(const Scene& scene, double spacing_m) {
  if (!(spacing_m > 0)) throw std::invalid_argument("sample_surface: spacing_m must be > 0");
  std::vector<Eigen::Vector3d> out;
  for (const auto& f : scene.faces) {
    const int nu = std::max(1, static_cast<int>(std::ceil(2 * f.half_u / spacing_m)));
    const int nv = std::max(1, static_cast<int>(std::ceil(2 * f.half_v / spacing_m)));
    const double su = 2 * f.half_u / nu;
    const double sv = 2 * f.half_v / nv;
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i)
        out.push_back(f.center + (-f.half_u + (i + 0.5) * su) * f.axis_u +
                      (-f.half_v + (j + 0.5) * sv) * f.axis_v);
  }
  return out;
}

int Sequence::default_frames(SceneKind kind) {
  switch (kind) {
    case SceneKind::kRoom:
      return 240;
    case SceneKind::kCorridor:
      return 300;
    case SceneKind::kBoxes:
      return 600;
  }
  return 0;
}

Sequence::Sequence(const SequenceOptions& options) : options_(options) {
  frames_ = options.frames < 0 ? default_frames(options.kind) : options.frames;
  switch (options.kind) {
    case SceneKind::kRoom:
      static_ = build_room();
      break;
    case SceneKind::kCorridor:
      static_ = build_corridor();
      break;
    case SceneKind::kBoxes: {
      const double h = options.camera_height_m;
      if (!(h > 0.05)) throw std::invalid_argument("camera_height_m must be > 0.05 m");
      static_.materials = {
          material(0.62f, 0.64f, 0.66f, 0.70f),  // hall walls
          // Low-contrast belt and cardboard: the box outline is the strongest edge.
          material(0.26f, 0.26f, 0.28f, 0.25f, 0.0008f, 0.1f),  // platform (belt)
          material(0.35f, 0.55f, 0.72f, 0.15f, 0.0008f, 0.1f),  // cardboard
      };
      add_box(static_, at(0, 0, 1.1), {8.0, 8.0, 4.0}, 0, true, 500);
      add_box(static_, at(0, 0, -0.45), {2.4 * h + 0.8, 1.4 * h + 0.6, 0.9}, 1, false, 501);
      box_material_ = 2;
      platform_ = Eigen::Vector4d(0, 0, 1, 0);
      break;
    }
  }
}

int Sequence::box_cycle_frames() const {
  return options_.box_empty_frames + 2 * options_.box_move_frames + options_.box_still_frames;
}

Eigen::Isometry3d Sequence::T_world_camera(int i) const {
  const double s = frames_ > 1 ? static_cast<double>(i) / (frames_ - 1) : 0.0;
  switch (options_.kind) {
    case SceneKind::kRoom: {
      // A 2.6 m sweep along the table at 1.45-1.55 m, looking down across it with a
      // gentle yaw: about 5 x 2.2 x 1.4 m of it is within the 3 m depth range.
      const double e = 0.5 - 0.5 * std::cos(kPi * s);  // eases in and out
      const Eigen::Vector3d eye(-1.3 + 2.6 * e, -2.0 + 0.1 * std::sin(2 * kPi * s),
                                1.5 + 0.05 * std::sin(2 * kPi * 1.5 * s));
      const Eigen::Vector3d target(eye.x() * 0.8 + 0.35 * std::sin(2 * kPi * 1.1 * s),
                                   0.3 + 0.25 * std::sin(2 * kPi * 0.8 * s + 1.0),
                                   0.75 + 0.1 * std::sin(2 * kPi * 0.7 * s));
      return look_at(eye, target);
    }
    case SceneKind::kCorridor: {
      // 26.5 m along the corridor with a gentle sway, yaw and pitch.
      const Eigen::Vector3d eye(26.5 * s, 0.25 * std::sin(2 * kPi * 1.5 * s),
                                1.5 + 0.05 * std::sin(2 * kPi * 3 * s));
      const double yaw = 0.30 * std::sin(2 * kPi * 2.0 * s);
      const double pitch = -0.08 + 0.05 * std::sin(2 * kPi * 2.5 * s);
      const Eigen::Vector3d dir(std::cos(yaw) * std::cos(pitch), std::sin(yaw) * std::cos(pitch),
                                std::sin(pitch));
      return look_at(eye, eye + dir);
    }
    case SceneKind::kBoxes: {
      const Eigen::Vector3d eye(0, 0, options_.camera_height_m);
      return look_at(eye, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY());
    }
  }
  return Eigen::Isometry3d::Identity();
}

BoxEvent Sequence::event_of(int cycle) const {
  if (!options_.box_mixed) return BoxEvent::kSingle;
  constexpr BoxEvent kPattern[] = {BoxEvent::kSingle, BoxEvent::kPair,   BoxEvent::kSingle,
                                   BoxEvent::kBorder, BoxEvent::kSingle, BoxEvent::kNonBox};
  return kPattern[cycle % 6];
}

std::vector<BoxState> Sequence::box_states(int cycle, int q) const {
  const double h = options_.camera_height_m;
  const std::uint64_t seed = options_.seed;
  auto u = [&](int k) { return hash_uniform(seed, 0xB0C5ull + static_cast<std::uint64_t>(cycle), k); };
  const BoxEvent event = event_of(cycle);
  // Sizes scale with the camera height so that every box fits the colour view.
  const double L = h * (0.20 + 0.35 * u(0));
  const double W = std::min(L, h * (0.15 + 0.25 * u(1)));
  const double H = h * (0.07 + 0.33 * u(2));
  double x_rest = (u(3) - 0.5) * 0.2 * h;
  const double y_rest = (u(4) - 0.5) * 0.1 * h;
  double yaw = (u(5) - 0.5) * kPi / 3;
  if (event == BoxEvent::kBorder) x_rest = 0.95 * h;  // the 90 deg depth view ends at x = h
  std::vector<BoxState> out;
  auto place = [&](int part, const Eigen::Vector3d& size, double y) {
    BoxState b;
    b.id = cycle;
    b.part = part;
    b.event = event;
    b.is_box = event != BoxEvent::kNonBox;
    b.size_m = size;
    const int M = options_.box_move_frames;
    const int S = options_.box_still_frames;
    const double travel = 1.2 * h + L;
    double x = x_rest;
    if (q < M) {
      x = x_rest - (1.0 - static_cast<double>(q + 1) / (M + 1)) * travel;
    } else if (q >= M + S) {
      x = x_rest + static_cast<double>(q - M - S + 1) / (M + 1) * travel;
    } else {
      b.stationary = true;
    }
    b.T_world_box = at(x, y, 0.5 * size.z(), yaw);
    out.push_back(b);
  };
  if (event == BoxEvent::kPair) {
    // Side by side across the belt, axis-aligned, a gap of 0.05 h between them.
    yaw = 0;
    const Eigen::Vector3d second(h * (0.15 + 0.15 * u(6)), h * (0.10 + 0.14 * u(7)),
                                 h * (0.07 + 0.25 * u(8)));
    const double gap = 0.05 * h;
    const double total = W + gap + second.y();
    place(0, Eigen::Vector3d(L, W, H), -0.5 * total + 0.5 * W);
    place(1, second, 0.5 * total - 0.5 * second.y());
  } else {
    place(0, Eigen::Vector3d(L, W, H), y_rest);
  }
  return out;
}

std::vector<BoxState> Sequence::boxes_at(int i) const {
  if (options_.kind != SceneKind::kBoxes || i < 0) return {};
  const int cycle = box_cycle_frames();
  const int q = i % cycle - options_.box_empty_frames;
  if (q < 0) return {};
  return box_states(i / cycle, q);
}

Scene Sequence::scene_at(int i) const {
  Scene s = static_;
  for (const auto& b : boxes_at(i)) {
    const int object = 2 * b.id + b.part;
    const auto seed = 1000u + static_cast<std::uint32_t>(object);
    if (b.is_box) {
      add_box(s, b.T_world_box, b.size_m, box_material_, false, seed, object);
      continue;
    }
    // L-shape inside the reported bounding box: a base of 2/3 of the height over the
    // whole footprint and a block of 1/3 on its -x half.
    const Eigen::Vector3d& z = b.size_m;
    Eigen::Isometry3d T_base = b.T_world_box, T_top = b.T_world_box;
    T_base.translate(Eigen::Vector3d(0, 0, -z.z() / 6));
    // The block is inset by 1 mm so that no two faces are coplanar.
    T_top.translate(Eigen::Vector3d(-z.x() / 4 + 0.001, 0, z.z() / 3));
    add_box(s, T_base, Eigen::Vector3d(z.x(), z.y(), 2 * z.z() / 3), box_material_, false, seed, object);
    add_box(s, T_top, Eigen::Vector3d(z.x() / 2 - 0.002, z.y() - 0.002, z.z() / 3), box_material_, false,
            seed + 7919u, object);
  }
  return s;
}

}  // namespace rgbdflow::synth
