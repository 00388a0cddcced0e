#include "vision/icp_kdtree.hpp"

#include <algorithm>

namespace procam::vision {
namespace {
constexpr int kLeafSize = 12;
float d2(const cv::Vec3f& a, const cv::Vec3f& b) {
  const cv::Vec3f d = a - b;
  return d.dot(d);
}
}  // namespace

KdTree::KdTree(const std::vector<cv::Vec3f>& points) : pts_(points), order_(points.size()) {
  for (std::size_t i = 0; i < order_.size(); ++i) order_[i] = int(i);
  if (!order_.empty()) {
    nodes_.reserve(2 * order_.size() / kLeafSize + 2);
    build(0, int(order_.size()), 0);
  }
}

int KdTree::build(int begin, int end, int depth) {
  const int id = int(nodes_.size());
  nodes_.push_back({begin, end});
  if (end - begin <= kLeafSize || depth > 60) return id;
  // Split the widest extent at its median.
  cv::Vec3f lo = pts_[std::size_t(order_[std::size_t(begin)])], hi = lo;
  for (int i = begin; i < end; ++i) {
    const cv::Vec3f& p = pts_[std::size_t(order_[std::size_t(i)])];
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], p[a]), hi[a] = std::max(hi[a], p[a]);
  }
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if (hi[a] - lo[a] > hi[axis] - lo[axis]) axis = a;
  const int mid = (begin + end) / 2;
  std::nth_element(
      order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
      [&](int x, int y) { return pts_[std::size_t(x)][axis] < pts_[std::size_t(y)][axis]; });
  const float split = pts_[std::size_t(order_[std::size_t(mid)])][axis];
  const int left = build(begin, mid, depth + 1);
  const int right = build(mid, end, depth + 1);
  nodes_[std::size_t(id)].axis = axis;
  nodes_[std::size_t(id)].split = split;
  nodes_[std::size_t(id)].left = left;
  nodes_[std::size_t(id)].right = right;
  return id;
}

template <class Visit>
void KdTree::search(int node, const cv::Vec3f& q, float& r2, Visit&& visit) const {
  const Node& n = nodes_[std::size_t(node)];
  if (n.axis < 0) {
    for (int i = n.begin; i < n.end; ++i) {
      const int idx = order_[std::size_t(i)];
      const float dd = d2(q, pts_[std::size_t(idx)]);
      if (dd <= r2) visit(idx, dd, r2);
    }
    return;
  }
  const float diff = q[n.axis] - n.split;
  const int first = diff < 0 ? n.left : n.right, second = diff < 0 ? n.right : n.left;
  search(first, q, r2, visit);
  if (diff * diff <= r2) search(second, q, r2, visit);
}

int KdTree::nearest(const cv::Vec3f& q, float max_dist, float* dist2) const {
  if (nodes_.empty()) return -1;
  float r2 = max_dist * max_dist;
  int best = -1;
  search(0, q, r2, [&](int idx, float dd, float& bound) {
    best = idx;
    bound = dd;
  });
  if (dist2 && best >= 0) *dist2 = r2;
  return best;
}

void KdTree::knearest(const cv::Vec3f& q, int k, float max_dist, std::vector<int>& out) const {
  out.clear();
  if (nodes_.empty() || k <= 0) return;
  std::vector<std::pair<float, int>> heap;  // max-heap of the k best
  float r2 = max_dist * max_dist;
  search(0, q, r2, [&](int idx, float dd, float& bound) {
    heap.emplace_back(dd, idx);
    std::push_heap(heap.begin(), heap.end());
    if (int(heap.size()) > k) {
      std::pop_heap(heap.begin(), heap.end());
      heap.pop_back();
    }
    if (int(heap.size()) == k) bound = heap.front().first;
  });
  std::sort_heap(heap.begin(), heap.end());
  for (const auto& h : heap) out.push_back(h.second);
}

void KdTree::radius(const cv::Vec3f& q, float r, std::vector<int>& out) const {
  out.clear();
  if (nodes_.empty()) return;
  float r2 = r * r;
  search(0, q, r2, [&](int idx, float, float&) { out.push_back(idx); });
}

}  // namespace procam::vision
