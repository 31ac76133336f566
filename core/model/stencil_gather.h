#pragma once
/// Gathering element stencils from the flat position vector, through vertex images
/// (sheet_elements.h), and mapping element derivatives back to the vertices they came from.

#include <Eigen/Core>
#include <array>

#include "core/model/sheet_elements.h"

namespace modalfold {

inline int stencil_vertex(int code, int vertex_count) {
  return code < 0 ? -1 : code % vertex_count;
}

/// i a0(x) + j a1(x) of an image that follows a free lattice.
inline Eigen::Vector3d lattice_translation(const SheetElements& el, const Eigen::VectorXd& x,
                                           const VertexImage& image) {
  const LatticeVectors a = el.free_lattice->read(x);
  return image.lattice_offset[0] * a[0] + image.lattice_offset[1] * a[1];
}

/// Positions of the stencil's slots [3N]; absent slots (-1) are zero.
template <int N>
Eigen::Matrix<double, 3 * N, 1> gather_positions(const SheetElements& el, const Eigen::VectorXd& x,
                                                 const std::array<int, N>& codes) {
  Eigen::Matrix<double, 3 * N, 1> local = Eigen::Matrix<double, 3 * N, 1>::Zero();
  for (int k = 0; k < N; ++k) {
    const int code = codes[k];
    if (code < 0) continue;
    if (code < el.vertex_count) {
      local.template segment<3>(3 * k) = x.segment<3>(3 * code);
    } else {
      const VertexImage& image = el.images[code / el.vertex_count];
      if (image.follows_lattice) {
        local.template segment<3>(3 * k) =
            x.segment<3>(3 * (code % el.vertex_count)) + lattice_translation(el, x, image);
      } else {
        local.template segment<3>(3 * k) =
            image.linear * x.segment<3>(3 * (code % el.vertex_count)) + image.offset;
      }
    }
  }
  return local;
}

/// Displacements of the slots: images transform them by A only.
template <int N>
Eigen::Matrix<double, 3 * N, 1> gather_displacements(const SheetElements& el,
                                                     const Eigen::VectorXd& u,
                                                     const std::array<int, N>& codes) {
  Eigen::Matrix<double, 3 * N, 1> local = Eigen::Matrix<double, 3 * N, 1>::Zero();
  for (int k = 0; k < N; ++k) {
    const int code = codes[k];
    if (code < 0) continue;
    const Eigen::Vector3d du = u.segment<3>(3 * (code % el.vertex_count));
    local.template segment<3>(3 * k) =
        code < el.vertex_count ? du : el.images[code / el.vertex_count].linear * du;
  }
  return local;
}

/// True if some slot is an image with A ≠ I, whose derivatives need the chain rule.
template <int N>
bool has_linear_image(const SheetElements& el, const std::array<int, N>& codes) {
  for (int code : codes) {
    if (code >= el.vertex_count && !el.images[code / el.vertex_count].pure_translation) return true;
  }
  return false;
}

/// Chain rule through the images: g ← Tᵀ g and H ← Tᵀ H T with T = blockdiag(A_slot).
template <int N>
void pull_back(const SheetElements& el, const std::array<int, N>& codes,
               Eigen::Matrix<double, 3 * N, 1>* gradient,
               Eigen::Matrix<double, 3 * N, 3 * N>* hessian) {
  Eigen::Matrix3d A[N];
  for (int k = 0; k < N; ++k) {
    A[k] = codes[k] >= el.vertex_count ? el.images[codes[k] / el.vertex_count].linear
                                       : Eigen::Matrix3d::Identity();
  }
  if (gradient != nullptr) {
    for (int k = 0; k < N; ++k)
      gradient->template segment<3>(3 * k) =
          A[k].transpose() * gradient->template segment<3>(3 * k);
  }
  if (hessian != nullptr) {
    for (int p = 0; p < N; ++p) {
      for (int q = 0; q < N; ++q) {
        hessian->template block<3, 3>(3 * p, 3 * q) =
            A[p].transpose() * hessian->template block<3, 3>(3 * p, 3 * q) * A[q];
      }
    }
  }
}

}  // namespace modalfold
