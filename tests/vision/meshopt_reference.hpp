#pragma once
// meshoptimizer (Kapoulkine; quadric edge collapse) as docs/surface_model.md compares it with
// procam's simplifier: the full-resolution organised mesh simplified at the same target error,
// borders locked so no holes open. Shared by vision_simplify_bench (its time: simplify() alone)
// and vision_simplify_meshopt_test (its result), so both measure the same call.
#include <cstddef>
#include <vector>

#include <meshoptimizer.h>

#include "vision/mesh.hpp"

namespace procam::test {

class MeshoptimizerReference {
 public:
  explicit MeshoptimizerReference(const vision::TriangleMesh& full) : full_(full) {
    idx_.reserve(full.faces.size() * 3);
    for (const auto& f : full.faces)
      for (int k = 0; k < 3; ++k) idx_.push_back(unsigned(f[k]));
    dst_.resize(idx_.size());
    scale_ = meshopt_simplifyScale(pos(), full.vertices.size(), sizeof(cv::Vec3f));
  }
  // The target error is in meshoptimizer's relative units.
  std::size_t simplify(double epsilon_mm) {
    float err = 0;
    n_ = meshopt_simplify(dst_.data(), idx_.data(), idx_.size(), pos(), full_.vertices.size(),
                          sizeof(cv::Vec3f), 0, float(epsilon_mm / scale_),
                          meshopt_SimplifyLockBorder, &err);
    return n_;
  }
  // The last simplify()'s triangles over the full mesh's vertices (and their pixels).
  vision::TriangleMesh result() const {
    vision::TriangleMesh out;
    out.vertices = full_.vertices;
    out.pixel = full_.pixel;
    for (std::size_t i = 0; i + 2 < n_; i += 3)
      out.faces.emplace_back(int(dst_[i]), int(dst_[i + 1]), int(dst_[i + 2]));
    return out;
  }

 private:
  const float* pos() const { return &full_.vertices[0][0]; }
  const vision::TriangleMesh& full_;
  std::vector<unsigned> idx_, dst_;
  float scale_ = 1;
  std::size_t n_ = 0;
};

}  // namespace procam::test
