// Winner-take-all global map of planes. Each map plane keeps the parameters of the
// flattest observation (highest area / depth error) that ever covered it; others are
// not averaged in. Each plane holds an occupancy grid of cell_m cells in its own 2-D
// coordinates, which gives the overlap area of a new observation.
//   insert(obs): candidates = map planes within match_angle_deg and match_offset_m of
//   the observation; overlap = (observation cells also occupied in the candidate)
//   * cell_m^2; the candidate of largest overlap is the match when it has at least
//   min_overlap_cells. fitness = overlap / RMS distance of the observation's samples
//   to the map plane. If obs.flatness > plane.flatness the observation's plane wins
//   (normal, d replaced; cells re-projected onto it); cells are united either way.
//   No match: the observation becomes a new map plane.
#pragma once

#include <cstdint>
#include <unordered_set>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rgbdflow::planes {

struct WtaMapOptions {
  double cell_m = 0.05;          ///< occupancy cell side [m]
  double match_angle_deg = 5.0;  ///< [deg]
  double match_offset_m = 0.05;  ///< distance of the observation's centroid to the map plane [m]
  int min_overlap_cells = 4;
  double min_error_m = 1e-4;  ///< floor of the plane error in fitness [m]
};

struct WorldPlaneObservation {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< world, unit
  double d = 0;                                       ///< world [m]
  double flatness = 0;                                ///< [m]
  double rms_m = 0;
  std::uint64_t index = 0;               ///< frame
  std::vector<Eigen::Vector3f> samples;  ///< world [m]
};

struct WtaInsertResult {
  int map_plane = -1;  ///< matched or created plane
  bool matched = false;
  bool won = false;  ///< the observation's parameters now define the plane
  double overlap_m2 = 0;
  double map_rms_m = 0;
  double fitness = 0;
};

class WtaPlaneMap {
 public:
  struct Plane {
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
    double d = 0;
    double flatness = 0;
    double rms_m = 0;
    std::uint64_t source_index = 0;
    int observations = 0;
    Eigen::Vector3d u = Eigen::Vector3d::UnitX(), v = Eigen::Vector3d::UnitY();  ///< in-plane basis
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();                            ///< on the plane
    std::unordered_set<std::uint64_t> cells;
  };

  explicit WtaPlaneMap(const WtaMapOptions& options = {}) : o_(options) {}
  WtaInsertResult insert(const WorldPlaneObservation& obs);
  [[nodiscard]] const std::vector<Plane>& planes() const { return planes_; }
  [[nodiscard]] const WtaMapOptions& options() const { return o_; }
  /// Centres of a plane's occupied cells (world).
  [[nodiscard]] std::vector<Eigen::Vector3f> cell_centres(const Plane& p) const;
  [[nodiscard]] double area_m2(const Plane& p) const {
    return static_cast<double>(p.cells.size()) * o_.cell_m * o_.cell_m;
  }

 private:
  [[nodiscard]] std::uint64_t key(const Plane& p, const Eigen::Vector3d& x) const;
  static void set_plane(Plane& p, const Eigen::Vector3d& n, double d);
  WtaMapOptions o_;
  std::vector<Plane> planes_;
};

}  // namespace rgbdflow::planes
