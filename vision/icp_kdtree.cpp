#include "vision/icp_kdtree.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

#include <nanoflann.hpp>

namespace procam::vision {
namespace {

// nanoflann's dataset interface over the caller's points.
struct PointsAdaptor {
  const std::vector<cv::Vec3f>& pts;
  std::size_t kdtree_get_point_count() const { return pts.size(); }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const {
    return pts[i][static_cast<int>(dim)];
  }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;  // let the index compute it
  }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointsAdaptor>,
                                                 PointsAdaptor, 3, std::uint32_t>;

// nanoflann keeps a point whose squared distance is below the worst distance: the bound just
// above r^2 makes "within r" inclusive, as the queries promise.
float inclusiveBound(float r) {
  return std::nextafter(r * r, std::numeric_limits<float>::infinity());
}

// The k nearest within a bound, closest first, in nanoflann's result-set interface: the bound is
// the worst distance from the start, so the search prunes by it from the root.
class BoundedNearest {
 public:
  BoundedNearest(std::size_t k, float bound, std::vector<std::pair<float, std::uint32_t>>& out)
      : k_(k), bound_(bound), out_(out) {
    out_.clear();
  }
  bool full() const { return out_.size() == k_; }
  float worstDist() const { return full() ? out_.back().first : bound_; }
  bool addPoint(float d2, std::uint32_t index) {
    auto at = out_.begin();
    while (at != out_.end() && at->first <= d2) ++at;
    out_.insert(at, {d2, index});
    if (out_.size() > k_) out_.pop_back();
    return true;
  }

 private:
  std::size_t k_;
  float bound_;
  std::vector<std::pair<float, std::uint32_t>>& out_;
};

// The one nearest within a bound, without an allocation per query (ICP asks this for every
// point of every iteration).
class BoundedNearestOne {
 public:
  explicit BoundedNearestOne(float bound) : worst_(bound) {}
  bool full() const { return found_; }
  float worstDist() const { return worst_; }
  bool addPoint(float d2, std::uint32_t index) {
    if (d2 < worst_) {
      worst_ = d2;
      index_ = index;
      found_ = true;
    }
    return true;
  }
  bool found() const { return found_; }
  std::uint32_t index() const { return index_; }

 private:
  float worst_;
  std::uint32_t index_ = 0;
  bool found_ = false;
};

}  // namespace

struct KdTree::Index {
  explicit Index(const std::vector<cv::Vec3f>& points)
      : adaptor{points}, tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10)) {
    tree.buildIndex();
  }
  PointsAdaptor adaptor;
  Tree tree;
};

KdTree::KdTree(const std::vector<cv::Vec3f>& points) : index_(std::make_unique<Index>(points)) {}
KdTree::~KdTree() = default;

int KdTree::nearest(const cv::Vec3f& q, float max_dist, float* dist2) const {
  BoundedNearestOne result(inclusiveBound(max_dist));
  index_->tree.findNeighbors(result, q.val, nanoflann::SearchParams());
  if (!result.found()) return -1;
  if (dist2 != nullptr) *dist2 = result.worstDist();
  return static_cast<int>(result.index());
}

void KdTree::knearest(const cv::Vec3f& q, int k, float max_dist, std::vector<int>& out) const {
  out.clear();
  if (k <= 0) return;
  std::vector<std::pair<float, std::uint32_t>> found;
  found.reserve(static_cast<std::size_t>(k) + 1);
  BoundedNearest result(static_cast<std::size_t>(k), inclusiveBound(max_dist), found);
  index_->tree.findNeighbors(result, q.val, nanoflann::SearchParams());
  for (const auto& f : found) out.push_back(static_cast<int>(f.second));
}

void KdTree::radius(const cv::Vec3f& q, float r, std::vector<int>& out) const {
  out.clear();
  std::vector<std::pair<std::uint32_t, float>> found;
  index_->tree.radiusSearch(q.val, inclusiveBound(r), found, nanoflann::SearchParams());
  for (const auto& f : found) out.push_back(static_cast<int>(f.first));
}

}  // namespace procam::vision
