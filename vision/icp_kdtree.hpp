#pragma once
// The 3D k-d tree of ICP, cloud merging and normal estimation on unorganised clouds: nanoflann's
// (Debian libnanoflann-dev; Blanco and Rai, 2014) static single index over the cloud's points,
// behind the three queries those need.
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

namespace procam::vision {

class KdTree {
 public:
  explicit KdTree(
      const std::vector<cv::Vec3f>& points);  // keeps a reference: points must outlive it
  ~KdTree();
  KdTree(const KdTree&) = delete;
  KdTree& operator=(const KdTree&) = delete;

  // Index of the nearest point within max_dist (inclusive), or -1.
  int nearest(const cv::Vec3f& q, float max_dist, float* dist2 = nullptr) const;
  // Up to k nearest within max_dist, closest first.
  void knearest(const cv::Vec3f& q, int k, float max_dist, std::vector<int>& out) const;
  // Every point within r (inclusive), closest first.
  void radius(const cv::Vec3f& q, float r, std::vector<int>& out) const;

  struct Index;

 private:
  std::unique_ptr<Index> index_;
};

}  // namespace procam::vision
