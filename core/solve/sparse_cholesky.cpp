#include "core/solve/sparse_cholesky.h"

#include <cholmod.h>
#include <omp.h>

#include <algorithm>
#include <cassert>
#include <condition_variable>
#include <cstring>
#include <limits>
#include <mutex>
#include <optional>
#include <utility>

#include "core/solve/huge_page_memory.h"

extern "C" void openblas_set_num_threads(int);

namespace modalfold {
namespace {

/// Debian's CHOLMOD runs parts of the supernodal factorization in OpenMP regions of a fixed
/// team of 4 (its compile-time CHOLMOD_OMP_NUM_THREADS, which OMP_NUM_THREADS does not
/// change). The regions only clear and scatter a supernode's entries, one region per large
/// supernode, so a team gains nothing here: a team larger than the free cores spins and
/// oversubscribes them, and a dynamic team queries the load (two system calls) per region.
/// With no active levels allowed every region runs on the calling thread alone (numeric
/// factorization of the 40x40 sheet 14.5 -> 13.1 ms against dynamic teams, 160x160
/// 431 -> 415 ms; interleaved runs on the idle 2-core machine). max-active-levels-var is a
/// per-task ICV (GCC >= 11), so this affects the calling thread only and only around
/// CHOLMOD; the assembler keeps the threads it asks for. The regions only move entries, so
/// the factor is bit-identical whatever the team (checked: 1, 2 and 4 threads).
class SerialRegionScope {
 public:
  SerialRegionScope() : previous_(omp_get_max_active_levels()) { omp_set_max_active_levels(0); }
  ~SerialRegionScope() { omp_set_max_active_levels(previous_); }
  SerialRegionScope(const SerialRegionScope&) = delete;
  SerialRegionScope& operator=(const SerialRegionScope&) = delete;

 private:
  int previous_;
};

/// OpenBLAS (Debian's pthread flavour) has one thread count per process, and the supernodal
/// factor's bits depend on it (its dense kernels split their sums by thread). Each call into
/// CHOLMOD holds a lease on the count it asks for: calls asking the same count share it, a
/// call asking another waits until they end (and, once one waits, newcomers queue behind
/// it), so every factorization and solve runs at its own count whatever else the process
/// computes, and same-count calls (the usual case, every job at 1 thread) never wait.
class BlasThreadsLease {
 public:
  explicit BlasThreadsLease(int threads) {
    Shared& shared = instance();
    std::unique_lock<std::mutex> lock(shared.mutex);
    if (!(shared.users == 0 || (shared.threads == threads && shared.waiting == 0))) {
      ++shared.waiting;
      shared.changed.wait(lock, [&] { return shared.users == 0; });
      --shared.waiting;
    }
    if (shared.threads != threads) {
      openblas_set_num_threads(threads);
      shared.threads = threads;
    }
    ++shared.users;
  }
  ~BlasThreadsLease() {
    Shared& shared = instance();
    const std::lock_guard<std::mutex> lock(shared.mutex);
    if (--shared.users == 0) shared.changed.notify_all();
  }
  BlasThreadsLease(const BlasThreadsLease&) = delete;
  BlasThreadsLease& operator=(const BlasThreadsLease&) = delete;

 private:
  struct Shared {
    std::mutex mutex;
    std::condition_variable changed;
    int threads = 0;  ///< the count last set (0: not yet, OpenBLAS's own default)
    int users = 0;
    int waiting = 0;
  };
  static Shared& instance() {
    static Shared shared;
    return shared;
  }
};

/// Supernode amalgamation: CHOLMOD merges a child into its parent supernode when the result
/// has at most nrelax[0] columns, or nrelax[1] / nrelax[2] columns with few enough explicit
/// zeros (zrelax, kept at CHOLMOD's defaults). Its defaults (4, 16, 48) suit general
/// matrices; a sheet's Hessian has 3x3 vertex blocks and fills in smoothly, and four times
/// larger limits halve to third the number of supernodes, so the dense kernels run on larger
/// blocks and the per-supernode bookkeeping runs less often. Measured (numeric
/// factorization, interleaved runs, idle machine): 20x20 sheet 2.8 -> 2.2 ms, 40x40
/// 18.3 -> 12.7 ms, 80x80 85 -> 71 ms, 160x160 387 -> 343 ms.
constexpr size_t kRelaxedSupernodeColumns[3] = {16, 64, 192};

/// CHOLMOD's default strategy tries METIS after AMD only when AMD's factor has at least this
/// many flops per nonzero and this many nonzeros per entry of the matrix's triangle
/// (cholmod_core.h, Common->nmethods): the same test decides when the grouped nested
/// dissection is tried.
constexpr double kNestedDissectionFlopsPerFactorValue = 500.0;
constexpr double kNestedDissectionFactorValuesPerEntry = 5.0;

/// CHOLMOD allocates through SuiteSparse's one process-wide table of memory functions: set
/// once, before the first CHOLMOD call, so that every block it frees came from the same
/// functions (huge_page_memory.h: its large arrays on huge pages).
void use_huge_page_memory() {
  static std::once_flag once;
  std::call_once(once, [] {
    SuiteSparse_config.malloc_func = huge_page_malloc;
    SuiteSparse_config.calloc_func = huge_page_calloc;
    SuiteSparse_config.realloc_func = huge_page_realloc;
    SuiteSparse_config.free_func = huge_page_free;
  });
}

}  // namespace

struct SparseCholesky::Impl {
  cholmod_common common;
  cholmod_factor* factor = nullptr;
  bool is_factorized = false;

  int threads;
  CholeskyOrdering ordering;
  ColumnGroups groups;

  Impl(CholeskyMethod method, int blas_threads, CholeskyOrdering ordering_choice)
      : threads(std::max(1, blas_threads)), ordering(ordering_choice) {
    use_huge_page_memory();
    cholmod_start(&common);
    common.print = 0;
    common.error_handler = nullptr;
    common.final_ll = 1;  // LLᵀ in both modes, so "not positive definite" is always reported
    for (int k = 0; k < 3; ++k) common.nrelax[k] = kRelaxedSupernodeColumns[k];
    switch (method) {
      case CholeskyMethod::kAuto:
        common.supernodal = CHOLMOD_AUTO;
        break;
      case CholeskyMethod::kSimplicial:
        common.supernodal = CHOLMOD_SIMPLICIAL;
        break;
      case CholeskyMethod::kSupernodal:
        common.supernodal = CHOLMOD_SUPERNODAL;
        break;
    }
    if (ordering == CholeskyOrdering::kNestedDissection) {
      common.nmethods = 1;
      common.method[0].ordering = CHOLMOD_METIS;
    }
  }

  /// An analysis of `a` by the one ordering method `method` (with `order` for CHOLMOD_GIVEN),
  /// the common's own methods restored after it.
  cholmod_factor* analyze_by(cholmod_sparse& a, int method, const std::vector<int>* order) {
    const SerialRegionScope serial;
    const int methods = common.nmethods;
    const int first = common.method[0].ordering;
    common.nmethods = 1;
    common.method[0].ordering = method;
    int* perm = order != nullptr ? const_cast<int*>(order->data()) : nullptr;
    cholmod_factor* result = cholmod_analyze_p(&a, perm, nullptr, 0, &common);
    common.nmethods = methods;
    common.method[0].ordering = first;
    return result;
  }

  /// METIS's nested dissection of the groups' graph, as a column order (nullopt if METIS
  /// failed).
  std::optional<std::vector<int>> grouped_nested_dissection(const Matrix& upper) {
    std::vector<int> outer, inner;
    group_graph(upper, groups, outer, inner);
    cholmod_sparse graph = upper_view(static_cast<size_t>(groups.count), inner.size(), outer.data(),
                                      inner.data(), nullptr, true);
    std::vector<int> group_order(static_cast<size_t>(groups.count));
    const SerialRegionScope serial;
    if (!cholmod_metis(&graph, nullptr, 0, 0, group_order.data(), &common)) return std::nullopt;
    return expand_group_order(group_order, groups);
  }

  /// AMD's order of a matrix and the nonzeros and flops of its factor (from the column
  /// counts), without the symbolic factor that the analysis would also build.
  struct OrderTrial {
    std::vector<int> order;
    double values = 0.0;
    double flops = 0.0;
  };
  std::optional<OrderTrial> amd_trial(cholmod_sparse& a) {
    const size_t n = a.ncol;
    OrderTrial trial;
    trial.order.resize(n);
    std::vector<int> parent(n), post(n), column_count(n), first(n), level(n);
    const SerialRegionScope serial;
    if (!cholmod_amd(&a, nullptr, 0, trial.order.data(), &common) ||
        !cholmod_analyze_ordering(&a, CHOLMOD_AMD, trial.order.data(), nullptr, 0, parent.data(),
                                  post.data(), column_count.data(), first.data(), level.data(),
                                  &common))
      return std::nullopt;
    for (int c : column_count) {
      trial.values += c;
      trial.flops += static_cast<double>(c) * c;
    }
    return trial;
  }

  /// The analysis of `upper` with the column groups (set_column_groups): CHOLMOD's default
  /// strategy (AMD, then nested dissection where AMD fills much, the fewer factor values
  /// kept) with METIS on the groups' graph.
  cholmod_factor* analyze_grouped(const Matrix& upper) {
    cholmod_sparse a = view(upper);
    std::optional<OrderTrial> amd;
    if (ordering == CholeskyOrdering::kAuto) {
      amd = amd_trial(a);
      if (!amd) {
        const SerialRegionScope serial;
        return cholmod_analyze(&a, &common);
      }
      const double entries = static_cast<double>(std::max<Eigen::Index>(1, upper.nonZeros()));
      if (amd->flops < kNestedDissectionFlopsPerFactorValue * amd->values ||
          amd->values < kNestedDissectionFactorValuesPerEntry * entries)
        return analyze_by(a, CHOLMOD_GIVEN, &amd->order);
    }
    const std::optional<std::vector<int>> order = grouped_nested_dissection(upper);
    cholmod_factor* dissected = order ? analyze_by(a, CHOLMOD_GIVEN, &*order) : nullptr;
    if (!amd) return dissected != nullptr ? dissected : analyze_by(a, CHOLMOD_METIS, nullptr);
    if (dissected != nullptr && common.lnz < amd->values) return dissected;
    if (dissected != nullptr) cholmod_free_factor(&dissected, &common);
    return analyze_by(a, CHOLMOD_GIVEN, &amd->order);
  }
  ~Impl() {
    if (factor != nullptr) cholmod_free_factor(&factor, &common);
    cholmod_finish(&common);
  }

  /// A CHOLMOD view (no copy) of an n × n upper triangle in compressed columns: stype 1, its
  /// values `x`, or its pattern alone (`x` unused) where `pattern_only`.
  static cholmod_sparse upper_view(size_t n, size_t entries, int* outer, int* inner, double* x,
                                   bool pattern_only) {
    cholmod_sparse a;
    std::memset(&a, 0, sizeof(a));
    a.nrow = n;
    a.ncol = n;
    a.nzmax = entries;
    a.p = outer;
    a.i = inner;
    a.x = x;
    a.stype = 1;
    a.itype = CHOLMOD_INT;
    a.xtype = pattern_only ? CHOLMOD_PATTERN : CHOLMOD_REAL;
    a.dtype = CHOLMOD_DOUBLE;
    a.sorted = 1;
    a.packed = 1;
    return a;
  }
  /// A CHOLMOD view of an Eigen matrix's upper triangle.
  static cholmod_sparse view(const Matrix& m) {
    return upper_view(static_cast<size_t>(m.cols()), static_cast<size_t>(m.nonZeros()),
                      const_cast<int*>(m.outerIndexPtr()), const_cast<int*>(m.innerIndexPtr()),
                      const_cast<double*>(m.valuePtr()), false);
  }
};

SparseCholesky::SparseCholesky(CholeskyMethod method, int threads, CholeskyOrdering ordering)
    : impl_(std::make_unique<Impl>(method, threads, ordering)) {}
SparseCholesky::~SparseCholesky() = default;
SparseCholesky::SparseCholesky(SparseCholesky&&) noexcept = default;
SparseCholesky& SparseCholesky::operator=(SparseCholesky&&) noexcept = default;

void SparseCholesky::set_column_groups(ColumnGroups groups) { impl_->groups = std::move(groups); }

void SparseCholesky::analyze(const Matrix& upper) {
  assert(upper.isCompressed());
  if (impl_->factor != nullptr) cholmod_free_factor(&impl_->factor, &impl_->common);
  impl_->is_factorized = false;
  if (!impl_->groups.group.empty()) {
    assert(static_cast<Eigen::Index>(impl_->groups.group.size()) == upper.cols());
    impl_->factor = impl_->analyze_grouped(upper);
    return;
  }
  cholmod_sparse a = Impl::view(upper);
  const SerialRegionScope serial;
  impl_->factor = cholmod_analyze(&a, &impl_->common);
}

void SparseCholesky::analyze(const Matrix& upper, const std::vector<int>& order) {
  assert(upper.isCompressed() && static_cast<Eigen::Index>(order.size()) == upper.rows());
  if (impl_->factor != nullptr) cholmod_free_factor(&impl_->factor, &impl_->common);
  cholmod_sparse a = Impl::view(upper);
  impl_->factor = impl_->analyze_by(a, CHOLMOD_GIVEN, &order);
  impl_->is_factorized = false;
}

std::vector<int> SparseCholesky::ordering() const {
  const cholmod_factor* factor = impl_->factor;
  if (factor == nullptr) return {};
  const int* perm = static_cast<const int*>(factor->Perm);
  return std::vector<int>(perm, perm + factor->n);
}

int SparseCholesky::threads() const { return impl_->threads; }

bool SparseCholesky::analyzed() const { return impl_->factor != nullptr; }

bool SparseCholesky::factorize(const Matrix& upper, double shift) {
  assert(analyzed());
  cholmod_sparse a = Impl::view(upper);
  double beta[2] = {shift, 0.0};
  const SerialRegionScope serial;
  const BlasThreadsLease blas(impl_->threads);
  cholmod_factorize_p(&a, beta, nullptr, 0, impl_->factor, &impl_->common);
  impl_->is_factorized =
      impl_->common.status == CHOLMOD_OK && impl_->factor->minor == impl_->factor->n;
  return impl_->is_factorized;
}

bool SparseCholesky::factorized() const { return impl_->is_factorized; }

bool SparseCholesky::supernodal() const {
  return impl_->factor != nullptr && impl_->factor->is_super;
}

std::int64_t SparseCholesky::factor_values() const {
  const cholmod_factor* factor = impl_->factor;
  if (factor == nullptr) return 0;
  // A simplicial factor is allocated at factorization with the analysis's count.
  return factor->is_super ? static_cast<std::int64_t>(factor->xsize)
                          : static_cast<std::int64_t>(impl_->common.lnz);
}

std::int64_t SparseCholesky::factor_indices() const {
  const cholmod_factor* factor = impl_->factor;
  if (factor == nullptr) return 0;
  return factor->is_super ? static_cast<std::int64_t>(factor->ssize)
                          : static_cast<std::int64_t>(impl_->common.lnz);
}

Eigen::MatrixXd SparseCholesky::solve(const Eigen::MatrixXd& rhs) const {
  // Without a factorization (or with a right-hand side of another size) there is no
  // answer: NaN, which every caller's finiteness check turns into a failure, where
  // reading the missing factor crashed (a predictor after a failed first solve did).
  if (!factorized() || impl_->factor == nullptr ||
      rhs.rows() != static_cast<Eigen::Index>(impl_->factor->n)) {
    return Eigen::MatrixXd::Constant(rhs.rows(), rhs.cols(),
                                     std::numeric_limits<double>::quiet_NaN());
  }
  cholmod_dense b;
  std::memset(&b, 0, sizeof(b));
  b.nrow = static_cast<size_t>(rhs.rows());
  b.ncol = static_cast<size_t>(rhs.cols());
  b.nzmax = b.nrow * b.ncol;
  b.d = b.nrow;
  b.x = const_cast<double*>(rhs.data());
  b.xtype = CHOLMOD_REAL;
  b.dtype = CHOLMOD_DOUBLE;
  const SerialRegionScope serial;
  const BlasThreadsLease blas(impl_->threads);
  cholmod_dense* x = cholmod_solve(CHOLMOD_A, impl_->factor, &b, &impl_->common);
  Eigen::MatrixXd result =
      Eigen::Map<Eigen::MatrixXd>(static_cast<double*>(x->x), rhs.rows(), rhs.cols());
  cholmod_free_dense(&x, &impl_->common);
  return result;
}

Eigen::VectorXd SparseCholesky::solve(const Eigen::VectorXd& rhs) const {
  return solve(Eigen::MatrixXd(rhs)).col(0);
}

}  // namespace modalfold
