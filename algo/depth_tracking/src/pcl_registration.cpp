// PCL GICP / point-to-plane ICP behind a plain interface, and the tracker's GICP
// alignment; the only PCL translation unit of depth_tracking.
#include "rgbdflow/depth_tracking/pcl_registration.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>
#include <pcl/search/kdtree.h>

#include "rgbdflow/depth_tracking/depth_tracker.hpp"

namespace rgbdflow::mapping {

namespace {

/// A single-threaded kd-tree behind PCL's search::KdTree interface, so that PCL's
/// registration code runs unchanged without FLANN's per-query OpenMP region.
template <class PointT>
class PlainKdTree : public pcl::search::KdTree<PointT> {
 public:
  using Base = pcl::search::KdTree<PointT>;
  using typename Base::IndicesConstPtr;
  using typename Base::PointCloudConstPtr;
  using Ptr = std::shared_ptr<PlainKdTree>;

  PlainKdTree() : Base(false) {}

  void setInputCloud(const PointCloudConstPtr& cloud,
                     const IndicesConstPtr& indices = IndicesConstPtr()) override {
    this->input_ = cloud;
    this->indices_ = indices;
    idx_.resize(indices ? indices->size() : cloud->size());
    if (indices)
      std::copy(indices->begin(), indices->end(), idx_.begin());
    else
      std::iota(idx_.begin(), idx_.end(), 0);
    xyz_.resize(cloud->size());
    for (std::size_t i = 0; i < cloud->size(); ++i) xyz_[i] = (*cloud)[i].getVector3fMap();
    nodes_.clear();
    if (!idx_.empty()) build(0, static_cast<int>(idx_.size()));
  }

  int nearestKSearch(const PointT& point, int k, pcl::Indices& k_indices,
                     std::vector<float>& k_sqr_distances) const override {
    k = std::min<int>(k, static_cast<int>(idx_.size()));
    heap_.clear();
    if (k <= 0) return 0;
    search(0, point.getVector3fMap(), k);
    std::sort_heap(heap_.begin(), heap_.end());
    k_indices.resize(heap_.size());
    k_sqr_distances.resize(heap_.size());
    for (std::size_t i = 0; i < heap_.size(); ++i) {
      k_indices[i] = heap_[i].second;
      k_sqr_distances[i] = heap_[i].first;
    }
    return static_cast<int>(heap_.size());
  }

  int radiusSearch(const PointT& point, double radius, pcl::Indices& k_indices,
                   std::vector<float>& k_sqr_distances, unsigned int max_nn = 0) const override {
    // Not on the registration paths used here; a brute-force scan keeps it correct.
    k_indices.clear();
    k_sqr_distances.clear();
    const Eigen::Vector3f q = point.getVector3fMap();
    const float r2 = static_cast<float>(radius * radius);
    for (int i : idx_) {
      const float d2 = (xyz_[static_cast<std::size_t>(i)] - q).squaredNorm();
      if (d2 <= r2) {
        k_indices.push_back(i);
        k_sqr_distances.push_back(d2);
      }
    }
    if (max_nn > 0 && k_indices.size() > max_nn) {
      k_indices.resize(max_nn);
      k_sqr_distances.resize(max_nn);
    }
    return static_cast<int>(k_indices.size());
  }

 private:
  struct NodeRec {
    int begin, end;  // range in idx_ (leaf) or split info
    int axis = -1;   // -1 = leaf
    float split = 0;
    int left = -1, right = -1;
  };
  static constexpr int kLeaf = 12;

  int build(int begin, int end) {
    const int id = static_cast<int>(nodes_.size());
    nodes_.push_back({begin, end});
    if (end - begin <= kLeaf) return id;
    Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e30f), hi = Eigen::Vector3f::Constant(-1e30f);
    for (int i = begin; i < end; ++i) {
      lo = lo.cwiseMin(xyz_[static_cast<std::size_t>(idx_[static_cast<std::size_t>(i)])]);
      hi = hi.cwiseMax(xyz_[static_cast<std::size_t>(idx_[static_cast<std::size_t>(i)])]);
    }
    int axis;
    (hi - lo).maxCoeff(&axis);
    const int mid = (begin + end) / 2;
    std::nth_element(idx_.begin() + begin, idx_.begin() + mid, idx_.begin() + end, [&](int a, int b) {
      return xyz_[static_cast<std::size_t>(a)][axis] < xyz_[static_cast<std::size_t>(b)][axis];
    });
    const float split = xyz_[static_cast<std::size_t>(idx_[static_cast<std::size_t>(mid)])][axis];
    const int l = build(begin, mid);
    const int r = build(mid, end);
    nodes_[static_cast<std::size_t>(id)].axis = axis;
    nodes_[static_cast<std::size_t>(id)].split = split;
    nodes_[static_cast<std::size_t>(id)].left = l;
    nodes_[static_cast<std::size_t>(id)].right = r;
    return id;
  }

  void search(int id, const Eigen::Vector3f& q, int k) const {
    const NodeRec& n = nodes_[static_cast<std::size_t>(id)];
    if (n.axis < 0) {
      for (int i = n.begin; i < n.end; ++i) {
        const int p = idx_[static_cast<std::size_t>(i)];
        const float d2 = (xyz_[static_cast<std::size_t>(p)] - q).squaredNorm();
        if (static_cast<int>(heap_.size()) < k) {
          heap_.emplace_back(d2, p);
          std::push_heap(heap_.begin(), heap_.end());
        } else if (d2 < heap_.front().first) {
          std::pop_heap(heap_.begin(), heap_.end());
          heap_.back() = {d2, p};
          std::push_heap(heap_.begin(), heap_.end());
        }
      }
      return;
    }
    const float diff = q[n.axis] - n.split;
    const int near = diff < 0 ? n.left : n.right;
    const int far = diff < 0 ? n.right : n.left;
    search(near, q, k);
    if (static_cast<int>(heap_.size()) < k || diff * diff < heap_.front().first) search(far, q, k);
  }

  std::vector<int> idx_;
  std::vector<Eigen::Vector3f> xyz_;
  std::vector<NodeRec> nodes_;
  mutable std::vector<std::pair<float, int>> heap_;
};

template <class PointT>
typename pcl::PointCloud<PointT>::Ptr downsample(const CloudView& c, double voxel_m) {
  struct Acc {
    Eigen::Vector3f p = Eigen::Vector3f::Zero(), n = Eigen::Vector3f::Zero();
    int count = 0;
  };
  std::unordered_map<std::uint64_t, Acc> cells;
  const auto& pts = *c.points;
  const float inv = static_cast<float>(1.0 / voxel_m);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3f& p = pts[i];
    if (!p.allFinite()) continue;
    if (c.normals && !(*c.normals)[i].allFinite()) continue;
    const auto q = [&](float v) {
      return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v * inv)) + (1 << 20)) &
             0x1FFFFF;
    };
    Acc& a = cells[(q(p.x()) << 42) | (q(p.y()) << 21) | q(p.z())];
    a.p += p;
    if (c.normals) a.n += (*c.normals)[i];
    ++a.count;
  }
  auto cloud = std::make_shared<pcl::PointCloud<PointT>>();
  cloud->reserve(cells.size());
  for (const auto& [key, a] : cells) {
    PointT pt;
    pt.getVector3fMap() = a.p / static_cast<float>(a.count);
    if constexpr (std::is_same_v<PointT, pcl::PointNormal>) {
      const Eigen::Vector3f n = a.n.normalized();
      pt.normal_x = n.x();
      pt.normal_y = n.y();
      pt.normal_z = n.z();
      pt.curvature = 0;
    }
    cloud->push_back(pt);
  }
  return cloud;
}

template <class PointT, class Reg>
PclRegistrationResult run(Reg& reg, const CloudView& source, const CloudView& target,
                          const Eigen::Isometry3d& guess, const PclRegistrationOptions& o) {
  PclRegistrationResult r;
  const auto src = downsample<PointT>(source, o.voxel_m);
  const auto dst = downsample<PointT>(target, o.voxel_m);
  r.source_points = static_cast<int>(src->size());
  r.target_points = static_cast<int>(dst->size());
  if (src->size() < 20 || dst->size() < 20) {
    r.status = "too few points after " + std::to_string(o.voxel_m) + " m downsampling (" +
               std::to_string(src->size()) + " source, " + std::to_string(dst->size()) + " target)";
    return r;
  }
  if (o.fast_search) {
    reg.setSearchMethodTarget(std::make_shared<PlainKdTree<PointT>>());
    reg.setSearchMethodSource(std::make_shared<PlainKdTree<PointT>>());
  }
  reg.setInputSource(src);
  reg.setInputTarget(dst);
  reg.setMaxCorrespondenceDistance(o.max_correspondence_m);
  reg.setMaximumIterations(o.max_iterations);
  reg.setTransformationEpsilon(o.transformation_epsilon);
  pcl::PointCloud<PointT> aligned;
  reg.align(aligned, guess.matrix().cast<float>());
  r.converged = reg.hasConverged();
  r.fitness = reg.getFitnessScore(o.max_correspondence_m);
  Eigen::Matrix4d m = reg.getFinalTransformation().template cast<double>();
  r.T_target_source.matrix() = m;
  // Re-orthonormalise the float rotation.
  const Eigen::Quaterniond qn(r.T_target_source.linear());
  r.T_target_source.linear() = qn.normalized().toRotationMatrix();
  r.valid = r.converged && std::isfinite(r.fitness);
  r.status = r.valid ? "ok" : "PCL registration did not converge";
  return r;
}

}  // namespace

PclRegistrationResult pcl_register(const CloudView& source, const CloudView& target,
                                   const Eigen::Isometry3d& guess, const PclRegistrationOptions& o) {
  if (!source.points || !target.points) throw std::invalid_argument("pcl_register: missing points");
  if (o.method == PclRegistrationOptions::Method::kGicp) {
    pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> reg;
    return run<pcl::PointXYZ>(reg, {source.points, nullptr}, {target.points, nullptr}, guess, o);
  }
  if (!source.normals || !target.normals)
    throw std::invalid_argument("pcl_register: point-to-plane needs normals");
  pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal> reg;
  return run<pcl::PointNormal>(reg, source, target, guess, o);
}

AlignFn gicp_align(const PclRegistrationOptions& options) {
  return [options](const DepthPyramid& cur, const DepthPyramid& ref, const Eigen::Isometry3d& guess) {
    const auto r =
        pcl_register({&cur.levels[0].vertices, nullptr}, {&ref.levels[0].vertices, nullptr}, guess, options);
    IcpResult out;
    out.valid = r.valid;
    out.status = r.status;
    out.T_ref_cur = r.valid ? r.T_target_source : guess;
    out.inliers = r.source_points;
    out.inlier_share = 1.0;  // GICP reports no association share
    out.rms_m = std::sqrt(std::max(0.0, r.fitness));
    out.iterations = 1;
    return out;
  };
}

}  // namespace rgbdflow::mapping
