#pragma once
// A static 3D k-d tree (Bentley 1975, median splits) for the nearest-neighbour queries of ICP,
// cloud merging and normal estimation on unorganised clouds.
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace procam::vision {

class KdTree {
 public:
  explicit KdTree(
      const std::vector<cv::Vec3f>& points);  // keeps a reference: points must outlive it

  // Index of the nearest point within max_dist (inclusive), or -1.
  int nearest(const cv::Vec3f& q, float max_dist, float* dist2 = nullptr) const;
  // Up to k nearest within max_dist, closest first.
  void knearest(const cv::Vec3f& q, int k, float max_dist, std::vector<int>& out) const;
  // Every point within r.
  void radius(const cv::Vec3f& q, float r, std::vector<int>& out) const;

 private:
  struct Node {
    int begin, end;  // range in order_
    int left = -1, right = -1;
    int axis = -1;  // -1: leaf
    float split = 0;
  };
  int build(int begin, int end, int depth);
  template <class Visit>
  void search(int node, const cv::Vec3f& q, float& r2, Visit&& visit) const;

  const std::vector<cv::Vec3f>& pts_;
  std::vector<int> order_;
  std::vector<Node> nodes_;
};

}  // namespace procam::vision
