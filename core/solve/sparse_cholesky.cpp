#include "core/solve/sparse_cholesky.h"

#include <cholmod.h>
#include <omp.h>

#include <cassert>
#include <cstring>

extern "C" void openblas_set_num_threads(int);

namespace modalfold {
namespace {

/// Debian's CHOLMOD runs parts of the supernodal factorization in OpenMP regions of a fixed
/// team of 4 (its compile-time CHOLMOD_OMP_NUM_THREADS, which OMP_NUM_THREADS does not
/// change). With fewer free cores the team spins and oversubscribes them: a 43-iteration
/// extrapolation of the 40×40 sheet took 4.0–5.7 s on 2 shared cores, 1.8–2.0 s with the
/// team capped. Dynamic adjustment lets the runtime shrink the team to the free cores. It is
/// set for the calling thread only (dyn-var is a per-task ICV) and only around CHOLMOD, so
/// the assembler keeps the thread count it asks for. The regions only scatter and assemble
/// entries, so the factor is bit-identical whatever the team (checked: 1, 2 and 4 threads).
class DynamicTeamScope {
 public:
  DynamicTeamScope() : previous_(omp_get_dynamic()) { omp_set_dynamic(1); }
  ~DynamicTeamScope() { omp_set_dynamic(previous_); }
  DynamicTeamScope(const DynamicTeamScope&) = delete;
  DynamicTeamScope& operator=(const DynamicTeamScope&) = delete;

 private:
  int previous_;
};

}  // namespace

struct SparseCholesky::Impl {
  cholmod_common common;
  cholmod_factor* factor = nullptr;
  bool is_factorized = false;

  explicit Impl(CholeskyMethod method) {
    cholmod_start(&common);
    // One BLAS thread: dense kernels inside supernodal factorization then sum in a fixed
    // order, which keeps results bit-identical run to run.
    openblas_set_num_threads(1);
    common.print = 0;
    common.error_handler = nullptr;
    common.final_ll = 1;  // LLᵀ in both modes, so "not positive definite" is always reported
    switch (method) {
      case CholeskyMethod::kAuto: common.supernodal = CHOLMOD_AUTO; break;
      case CholeskyMethod::kSimplicial: common.supernodal = CHOLMOD_SIMPLICIAL; break;
      case CholeskyMethod::kSupernodal: common.supernodal = CHOLMOD_SUPERNODAL; break;
    }
  }
  ~Impl() {
    if (factor != nullptr) cholmod_free_factor(&factor, &common);
    cholmod_finish(&common);
  }

  /// A CHOLMOD view of an Eigen matrix (no copy; stype 1 = upper triangle stored).
  static cholmod_sparse view(const Matrix& m) {
    cholmod_sparse a;
    std::memset(&a, 0, sizeof(a));
    a.nrow = static_cast<size_t>(m.rows());
    a.ncol = static_cast<size_t>(m.cols());
    a.nzmax = static_cast<size_t>(m.nonZeros());
    a.p = const_cast<int*>(m.outerIndexPtr());
    a.i = const_cast<int*>(m.innerIndexPtr());
    a.x = const_cast<double*>(m.valuePtr());
    a.stype = 1;
    a.itype = CHOLMOD_INT;
    a.xtype = CHOLMOD_REAL;
    a.dtype = CHOLMOD_DOUBLE;
    a.sorted = 1;
    a.packed = 1;
    return a;
  }
};

SparseCholesky::SparseCholesky(CholeskyMethod method) : impl_(std::make_unique<Impl>(method)) {}
SparseCholesky::~SparseCholesky() = default;
SparseCholesky::SparseCholesky(SparseCholesky&&) noexcept = default;
SparseCholesky& SparseCholesky::operator=(SparseCholesky&&) noexcept = default;

void SparseCholesky::analyze(const Matrix& upper) {
  assert(upper.isCompressed());
  if (impl_->factor != nullptr) cholmod_free_factor(&impl_->factor, &impl_->common);
  cholmod_sparse a = Impl::view(upper);
  impl_->factor = cholmod_analyze(&a, &impl_->common);
  impl_->is_factorized = false;
}

bool SparseCholesky::analyzed() const { return impl_->factor != nullptr; }

bool SparseCholesky::factorize(const Matrix& upper, double shift) {
  assert(analyzed());
  cholmod_sparse a = Impl::view(upper);
  double beta[2] = {shift, 0.0};
  const DynamicTeamScope team;
  cholmod_factorize_p(&a, beta, nullptr, 0, impl_->factor, &impl_->common);
  impl_->is_factorized = impl_->common.status == CHOLMOD_OK &&
                         impl_->factor->minor == impl_->factor->n;
  return impl_->is_factorized;
}

bool SparseCholesky::factorized() const { return impl_->is_factorized; }

bool SparseCholesky::supernodal() const {
  return impl_->factor != nullptr && impl_->factor->is_super;
}

Eigen::MatrixXd SparseCholesky::solve(const Eigen::MatrixXd& rhs) const {
  assert(factorized());
  cholmod_dense b;
  std::memset(&b, 0, sizeof(b));
  b.nrow = static_cast<size_t>(rhs.rows());
  b.ncol = static_cast<size_t>(rhs.cols());
  b.nzmax = b.nrow * b.ncol;
  b.d = b.nrow;
  b.x = const_cast<double*>(rhs.data());
  b.xtype = CHOLMOD_REAL;
  b.dtype = CHOLMOD_DOUBLE;
  cholmod_dense* x = cholmod_solve(CHOLMOD_A, impl_->factor, &b, &impl_->common);
  Eigen::MatrixXd result = Eigen::Map<Eigen::MatrixXd>(static_cast<double*>(x->x), rhs.rows(), rhs.cols());
  cholmod_free_dense(&x, &impl_->common);
  return result;
}

Eigen::VectorXd SparseCholesky::solve(const Eigen::VectorXd& rhs) const {
  return solve(Eigen::MatrixXd(rhs)).col(0);
}

}  // namespace modalfold
