#pragma once
/// Assembly of a sheet's energy, gradient and sparse Hessian over a DofMap's free DOFs into a
/// sparsity pattern built once (upper triangle, column-major, as CHOLMOD takes it): with
/// x = x_fixed + P q, the reduced gradient Pᵀ g and Hessian Pᵀ H P. An image slot that follows
/// a free lattice moves with x_v and i a0 + j a1, so its row of P adds the lattice's rows.
///
/// Each element's local Hessian is scattered through a precomputed list of value slots, so
/// no triplets are rebuilt per call. With threads > 1, elements are split into contiguous
/// ranges, each thread accumulates into its own buffers and the buffers are summed in thread
/// order: results are deterministic for a given thread count.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <cstdint>
#include <vector>

#include "core/model/dof_map.h"
#include "core/model/energy_split.h"
#include "core/solve/huge_page_memory.h"
#include "core/solve/newton.h"

namespace modalfold {

class Sheet;

struct AssemblyOptions {
  int threads = 1;
  HessianProjection projection = HessianProjection::kNone;
};

using SparseUpper = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

struct Evaluation {
  EnergySplit energy;
  Eigen::VectorXd gradient;  ///< reduced (free DOFs)
  SparseUpper hessian;       ///< reduced, upper triangle, the assembler's pattern
  int projected_elements = 0;
};

class SheetAssembler {
 public:
  SheetAssembler(const Sheet& sheet, DofMap dofs, AssemblyOptions options = {});

  const DofMap& dofs() const { return dofs_; }
  const Sheet& sheet() const { return *sheet_; }
  const SparseUpper& pattern() const { return pattern_; }
  const AssemblyOptions& options() const { return options_; }

  /// Energy always; gradient and Hessian when asked. `out.hessian` keeps the pattern between
  /// calls (allocated on first use).
  void evaluate(const Eigen::VectorXd& x, const Eigen::VectorXd& rest_strains, bool gradient,
                bool hessian, Evaluation& out) const;

  /// (d ∇W / d rest_strains) · direction on the free DOFs: how the force changes when the
  /// rest strains move along `direction` (continuation predictor, adjoint sensitivities).
  Eigen::VectorXd rest_strain_force_derivative(const Eigen::VectorXd& x,
                                               const Eigen::VectorXd& direction) const;

 private:
  struct ElementSlots {
    /// element e uses entries [offsets[e], offsets[e+1]); on huge pages (huge_page_memory.h),
    /// these are the assembler's largest arrays
    HugePageVector<std::int32_t> offsets;
    HugePageVector<std::uint16_t> local;  ///< local flat index p * L + q
    HugePageVector<std::int32_t> value;   ///< index into the pattern's value array
    /// Weighted maps only (DofMap::is_weighted, a free lattice): the Hessian entry's weight
    /// w_p w_q, and the gradient's scatter Pᵀ g — element e's local coordinate
    /// gradient_local[k] adds gradient_weight[k] × g to unknown gradient_index[k] for k in
    /// [gradient_offsets[e], gradient_offsets[e+1]). Empty otherwise: weight 1, one unknown.
    bool weighted = false;
    std::vector<double> weight;
    std::vector<std::int32_t> gradient_offsets;
    std::vector<std::uint16_t> gradient_local;
    std::vector<std::int32_t> gradient_index;
    std::vector<double> gradient_weight;
  };
  /// The reduced Hessian's upper pattern, then each element kind's slots into it.
  void build_pattern();
  /// Element slots into pattern_: each element's upper local entries, or with a weighted DOF
  /// map (build_weighted_slots) its weighted entries and gradient scatter.
  template <class Elements>
  void build_slots(const Elements& elements, ElementSlots& slots) const;
  template <class Elements>
  void build_weighted_slots(const Elements& elements, ElementSlots& slots) const;

  const Sheet* sheet_;
  DofMap dofs_;
  AssemblyOptions options_;
  SparseUpper pattern_;
  ElementSlots membrane_slots_, hinge_slots_, shape_slots_;
};

}  // namespace modalfold
