#include "core/model/sheet_assembler.h"

#include <omp.h>

#include <algorithm>

#include "core/energy/hinge_bending.h"
#include "core/energy/membrane_stvk.h"
#include "core/energy/psd_projection.h"
#include "core/energy/shape_operator_bending.h"
#include "core/model/sheet.h"
#include "core/model/sheet_elements.h"
#include "core/model/stencil_gather.h"

namespace modalfold {
namespace {

template <int N>
std::array<int, 3 * N> reduced_dofs(const DofMap& dofs, int vertex_count,
                                    const std::array<int, N>& codes) {
  std::array<int, 3 * N> r;
  for (int k = 0; k < N; ++k) {
    const int v = stencil_vertex(codes[k], vertex_count);
    for (int a = 0; a < 3; ++a) r[3 * k + a] = v < 0 ? -1 : dofs.reduced_index(3 * v + a);
  }
  return r;
}

/// Rows of P for a stencil's local coordinates (weighted maps): the slot vertex's DOF entries,
/// plus i × a0's and j × a1's rows for an image that follows a free lattice; repeated
/// unknowns merged.
template <int N>
std::array<std::vector<DofEntry>, 3 * N> local_entries(const SheetElements& el, const DofMap& dofs,
                                                       const std::array<int, N>& codes) {
  std::array<std::vector<DofEntry>, 3 * N> rows;
  auto add = [](std::vector<DofEntry>& row, DofEntry entry) {
    for (DofEntry& e : row) {
      if (e.index == entry.index) {
        e.weight += entry.weight;
        return;
      }
    }
    row.push_back(entry);
  };
  for (int k = 0; k < N; ++k) {
    if (codes[k] < 0) continue;
    const int v = codes[k] % el.vertex_count;
    const VertexImage& image = el.images[codes[k] / el.vertex_count];
    for (int a = 0; a < 3; ++a) {
      std::vector<DofEntry>& row = rows[3 * k + a];
      for (const DofEntry& e : dofs.entries(3 * v + a)) add(row, e);
      if (!image.follows_lattice) continue;
      for (int vector = 0; vector < 2; ++vector) {
        const int times = image.lattice_offset[vector];
        if (times == 0) continue;
        for (const DofEntry& e : dofs.lattice_entries(vector, a))
          add(row, {e.index, times * e.weight});
      }
    }
  }
  return rows;
}

/// Pᵀ g of one element through precomputed gradient slots (weighted maps).
template <class Slots, class Local>
void scatter_weighted_gradient(const Slots& slots, int e, const Local& g,
                               Eigen::VectorXd& gradient) {
  for (int k = slots.gradient_offsets[e]; k < slots.gradient_offsets[e + 1]; ++k) {
    gradient[slots.gradient_index[k]] += slots.gradient_weight[k] * g[slots.gradient_local[k]];
  }
}

/// Adds one element's local force on its N vertices, pulled back through their images, to a
/// vector over the free DOFs.
template <int N, class Element, class Slots, class Local>
void add_element_force(const SheetElements& el, const DofMap& dofs, const Slots& slots, int e,
                       const Element& element, Local local, Eigen::VectorXd& result) {
  if (has_linear_image<N>(el, element.vertices))
    pull_back<N>(el, element.vertices, &local, nullptr);
  if (dofs.is_weighted()) {
    scatter_weighted_gradient(slots, e, local, result);
    return;
  }
  const auto r = reduced_dofs<N>(dofs, el.vertex_count, element.vertices);
  for (int p = 0; p < 3 * N; ++p) {
    if (r[p] >= 0) result[r[p]] += local[p];
  }
}

/// Per-thread accumulation target. `values` is its own buffer, or the output's (thread 0's
/// bending entries, see SheetAssembler::evaluate).
struct Accumulator {
  double energy = 0.0;
  Eigen::VectorXd gradient;
  Eigen::VectorXd own_values;
  double* values = nullptr;
  int projected = 0;
};

/// Evaluates elements [begin, end) of one kind and accumulates. `kernel(e, grad*, hess*)`
/// returns the element energy.
template <int L, class Elements, class Slots, class Kernel>
void accumulate_range(const SheetElements& el, const Elements& elements, int begin, int end,
                      const DofMap& dofs, const Slots& slots, bool want_gradient, bool want_hessian,
                      HessianProjection projection, const Kernel& kernel, Accumulator& acc) {
  Eigen::Matrix<double, L, 1> g;
  Eigen::Matrix<double, L, L> H;
  const bool weighted = slots.weighted;
  for (int e = begin; e < end; ++e) {
    acc.energy += kernel(e, want_gradient ? &g : nullptr, want_hessian ? &H : nullptr);
    if ((want_gradient || want_hessian) && has_linear_image<L / 3>(el, elements[e].vertices)) {
      pull_back<L / 3>(el, elements[e].vertices, want_gradient ? &g : nullptr,
                       want_hessian ? &H : nullptr);
    }
    if (want_gradient && weighted) {
      scatter_weighted_gradient(slots, e, g, acc.gradient);
    } else if (want_gradient) {
      const auto r = reduced_dofs<L / 3>(dofs, el.vertex_count, elements[e].vertices);
      for (int p = 0; p < L; ++p) {
        if (r[p] >= 0) acc.gradient[r[p]] += g[p];
      }
    }
    if (want_hessian) {
      if (projection == HessianProjection::kPerElement && project_to_psd(H)) ++acc.projected;
      const double* h = H.data();  // column-major: flat index q * L + p holds H(p, q)
      if (weighted) {
        for (int k = slots.offsets[e]; k < slots.offsets[e + 1]; ++k) {
          acc.values[slots.value[k]] += slots.weight[k] * h[slots.local[k]];
        }
      } else {
        for (int k = slots.offsets[e]; k < slots.offsets[e + 1]; ++k)
          acc.values[slots.value[k]] += h[slots.local[k]];
      }
    }
  }
}

/// Clears `out`'s Hessian (the pattern's, allocated on first use) and one membrane and one
/// bending accumulator per thread. Thread 0's bending entries accumulate in the output
/// itself: the final sum adds its membrane entries to them, b + m, which is m + b to the bit
/// (addition commutes), as when both had their own buffer, with one Hessian-sized buffer
/// fewer to clear and add.
void prepare_accumulators(const SparseUpper& pattern, bool want_gradient, bool want_hessian,
                          std::vector<Accumulator>& membrane, std::vector<Accumulator>& bending,
                          Evaluation& out) {
  const Eigen::Index n = pattern.rows(), nnz = pattern.nonZeros();
  if (want_hessian) {
    if (out.hessian.nonZeros() != nnz || out.hessian.rows() != n) out.hessian = pattern;
    Eigen::Map<Eigen::VectorXd>(out.hessian.valuePtr(), nnz).setZero();
  }
  for (size_t t = 0; t < membrane.size(); ++t) {
    for (Accumulator* acc : {&membrane[t], &bending[t]}) {
      if (want_gradient) acc->gradient = Eigen::VectorXd::Zero(n);
      if (!want_hessian) continue;
      if (t == 0 && acc == &bending[0]) {
        acc->values = out.hessian.valuePtr();
      } else {
        acc->own_values = Eigen::VectorXd::Zero(nnz);
        acc->values = acc->own_values.data();
      }
    }
  }
}

/// Visits the upper-triangle entries (row <= column) that the elements add to the reduced
/// Hessian, as visit(row, column), repeats included.
template <class Elements, class Visit>
void visit_upper_entries(const SheetElements& el, const DofMap& dofs, const Elements& elements,
                         const Visit& visit) {
  const bool weighted = dofs.is_weighted();
  for (const auto& element : elements) {
    constexpr int kVertices = std::tuple_size_v<std::decay_t<decltype(element.vertices)>>;
    if (weighted) {
      const auto rows = local_entries<kVertices>(el, dofs, element.vertices);
      for (const auto& row_p : rows) {
        for (const auto& row_q : rows) {
          for (const DofEntry& p : row_p) {
            for (const DofEntry& q : row_q) {
              if (p.index <= q.index) visit(p.index, q.index);
            }
          }
        }
      }
      continue;
    }
    const auto r = reduced_dofs<kVertices>(dofs, el.vertex_count, element.vertices);
    for (int p : r) {
      for (int q : r) {
        if (p >= 0 && q >= 0 && p <= q) visit(p, q);
      }
    }
  }
}

/// The n × n upper pattern of the entries for_each_entry(visit) visits, values zero.
template <class ForEachEntry>
SparseUpper upper_pattern(int n, const ForEachEntry& for_each_entry) {
  // Two passes, counting each column's entries and then placing them into one array of that
  // exact size: growing a list of the ~10^6 entries instead (every element's upper triangle
  // on the 40x40 sheet) spent most of the construction copying and faulting in pages.
  std::vector<int> column_start(static_cast<size_t>(n) + 1, 0);
  for_each_entry([&](int, int column) { ++column_start[static_cast<size_t>(column) + 1]; });
  for (int c = 0; c < n; ++c) column_start[c + 1] += column_start[c];
  HugePageVector<int> column_rows(static_cast<size_t>(column_start.back()));
  {
    std::vector<int> next(column_start.begin(), column_start.end() - 1);
    for_each_entry(
        [&](int row, int column) { column_rows[static_cast<size_t>(next[column]++)] = row; });
  }
  // Each column sorted and de-duplicated, then moved down to follow the previous one (it
  // never overlaps it: columns only shrink), so column_rows becomes the inner indices.
  std::vector<int> column_outer(static_cast<size_t>(n) + 1, 0);
  int* all_rows = column_rows.data();
  for (int c = 0; c < n; ++c) {
    int* begin = all_rows + column_start[c];
    std::sort(begin, all_rows + column_start[c + 1]);
    int* end = std::unique(begin, all_rows + column_start[c + 1]);
    column_outer[c + 1] =
        static_cast<int>(std::copy(begin, end, all_rows + column_outer[c]) - all_rows);
  }
  const int unique_count = column_outer.back();

  SparseUpper pattern(n, n);
  pattern.resizeNonZeros(unique_count);
  std::copy(column_outer.begin(), column_outer.end(), pattern.outerIndexPtr());
  std::copy(all_rows, all_rows + unique_count, pattern.innerIndexPtr());
  std::fill(pattern.valuePtr(), pattern.valuePtr() + unique_count, 0.0);
  return pattern;
}

/// Index of entry (row, col) in the pattern's value array (the entry must be in it).
std::int32_t pattern_slot(const SparseUpper& pattern, int row, int col) {
  const int* inner = pattern.innerIndexPtr();
  const int* begin = inner + pattern.outerIndexPtr()[col];
  const int* end = inner + pattern.outerIndexPtr()[col + 1];
  return static_cast<std::int32_t>(std::lower_bound(begin, end, row) - inner);
}

}  // namespace

SheetAssembler::SheetAssembler(const Sheet& sheet, DofMap dofs, AssemblyOptions options)
    : sheet_(&sheet), dofs_(std::move(dofs)), options_(options) {
  build_pattern();
}

template <class Elements>
void SheetAssembler::build_weighted_slots(const Elements& elements, ElementSlots& slots) const {
  const SheetElements& el = sheet_->elements();
  slots.weighted = true;
  slots.offsets.assign(1, 0);
  slots.gradient_offsets.assign(1, 0);
  for (const auto& element : elements) {
    constexpr int kVertices = std::tuple_size_v<std::decay_t<decltype(element.vertices)>>;
    constexpr int kLocal = 3 * kVertices;
    const auto rows = local_entries<kVertices>(el, dofs_, element.vertices);
    for (int q = 0; q < kLocal; ++q) {
      for (const DofEntry& eq : rows[q]) {
        slots.gradient_local.push_back(static_cast<std::uint16_t>(q));
        slots.gradient_index.push_back(eq.index);
        slots.gradient_weight.push_back(eq.weight);
        for (int p = 0; p < kLocal; ++p) {
          for (const DofEntry& ep : rows[p]) {
            if (ep.index > eq.index) continue;
            slots.local.push_back(static_cast<std::uint16_t>(q * kLocal + p));
            slots.value.push_back(pattern_slot(pattern_, ep.index, eq.index));
            slots.weight.push_back(ep.weight * eq.weight);
          }
        }
      }
    }
    slots.offsets.push_back(static_cast<std::int32_t>(slots.value.size()));
    slots.gradient_offsets.push_back(static_cast<std::int32_t>(slots.gradient_index.size()));
  }
}

template <class Elements>
void SheetAssembler::build_slots(const Elements& elements, ElementSlots& slots) const {
  if (dofs_.is_weighted()) {
    build_weighted_slots(elements, slots);
    return;
  }
  const SheetElements& el = sheet_->elements();
  using Element = typename Elements::value_type;
  constexpr int kUpperEntries = [] {
    constexpr int kLocal = 3 * static_cast<int>(std::tuple_size_v<decltype(Element::vertices)>);
    return kLocal * (kLocal + 1) / 2;
  }();
  slots.offsets.reserve(elements.size() + 1);
  slots.offsets.assign(1, 0);
  slots.local.reserve(elements.size() * kUpperEntries);  // exact unless DOFs are fixed
  slots.value.reserve(elements.size() * kUpperEntries);
  for (const auto& element : elements) {
    constexpr int kVertices = std::tuple_size_v<std::decay_t<decltype(element.vertices)>>;
    constexpr int kLocal = 3 * kVertices;
    const auto r = reduced_dofs<kVertices>(dofs_, el.vertex_count, element.vertices);
    for (int q = 0; q < kLocal; ++q) {
      for (int p = 0; p < kLocal; ++p) {
        if (r[p] < 0 || r[q] < 0 || r[p] > r[q]) continue;
        slots.local.push_back(static_cast<std::uint16_t>(q * kLocal + p));
        slots.value.push_back(pattern_slot(pattern_, r[p], r[q]));
      }
    }
    slots.offsets.push_back(static_cast<std::int32_t>(slots.value.size()));
  }
}

void SheetAssembler::build_pattern() {
  const SheetElements& el = sheet_->elements();
  const bool hinge_model = sheet_->bending() == BendingModel::kHinge;
  auto for_each_entry = [&](const auto& visit) {
    visit_upper_entries(el, dofs_, el.membrane, visit);
    if (hinge_model)
      visit_upper_entries(el, dofs_, el.hinges, visit);
    else
      visit_upper_entries(el, dofs_, el.shape_operators, visit);
  };
  pattern_ = upper_pattern(dofs_.free_count(), for_each_entry);
  build_slots(el.membrane, membrane_slots_);
  if (hinge_model)
    build_slots(el.hinges, hinge_slots_);
  else
    build_slots(el.shape_operators, shape_slots_);
}

void SheetAssembler::evaluate(const Eigen::VectorXd& x, const Eigen::VectorXd& rest_strains,
                              bool want_gradient, bool want_hessian, Evaluation& out) const {
  const SheetElements& el = sheet_->elements();
  const bool hinge_model = sheet_->bending() == BendingModel::kHinge;
  const int threads = std::max(1, options_.threads);
  const int n = dofs_.free_count();
  const auto nnz = pattern_.nonZeros();

  std::vector<Accumulator> membrane_acc(threads), bending_acc(threads);
  prepare_accumulators(pattern_, want_gradient, want_hessian, membrane_acc, bending_acc, out);

  auto membrane_kernel = [&](int e, Vector9d* g, Matrix9d* H) {
    const auto& m = el.membrane[e];
    return membrane_energy(gather_positions<3>(el, x, m.vertices), m.rest, el.membrane_stiffness, g,
                           H);
  };
  auto hinge_kernel = [&](int e, Vector12d* g, Matrix12d* H) {
    const auto& h = el.hinges[e];
    return hinge_energy(gather_positions<4>(el, x, h.vertices), h.weight, rest_strains[e], g, H);
  };
  auto shape_kernel = [&](int e, Vector18d* g, Matrix18d* H) {
    const auto& s = el.shape_operators[e];
    return shape_operator_energy(gather_positions<6>(el, x, s.vertices), s.rest,
                                 el.bending_stiffness, rest_strains.segment<3>(3 * e), g, H);
  };

  auto run = [&](int t) {
    auto range = [&](size_t count) {
      return std::pair<int, int>(static_cast<int>(count * t / threads),
                                 static_cast<int>(count * (t + 1) / threads));
    };
    auto [mb, me] = range(el.membrane.size());
    accumulate_range<9>(el, el.membrane, mb, me, dofs_, membrane_slots_, want_gradient,
                        want_hessian, options_.projection, membrane_kernel, membrane_acc[t]);
    if (hinge_model) {
      auto [hb, he] = range(el.hinges.size());
      accumulate_range<12>(el, el.hinges, hb, he, dofs_, hinge_slots_, want_gradient, want_hessian,
                           options_.projection, hinge_kernel, bending_acc[t]);
    } else {
      auto [sb, se] = range(el.shape_operators.size());
      accumulate_range<18>(el, el.shape_operators, sb, se, dofs_, shape_slots_, want_gradient,
                           want_hessian, options_.projection, shape_kernel, bending_acc[t]);
    }
  };
  if (threads == 1) {
    run(0);
  } else {
#pragma omp parallel for schedule(static, 1) num_threads(threads)
    for (int t = 0; t < threads; ++t) run(t);
  }

  // Sum in a fixed order so the result does not depend on thread timing.
  out.energy = EnergySplit{};
  out.projected_elements = 0;
  if (want_gradient) out.gradient = Eigen::VectorXd::Zero(n);
  for (int t = 0; t < threads; ++t) {
    out.energy.membrane += membrane_acc[t].energy;
    out.energy.bending += bending_acc[t].energy;
    out.projected_elements += membrane_acc[t].projected + bending_acc[t].projected;
    if (want_gradient) out.gradient += membrane_acc[t].gradient + bending_acc[t].gradient;
    if (!want_hessian) continue;
    Eigen::Map<Eigen::VectorXd> values(out.hessian.valuePtr(), nnz);
    if (t == 0) {
      values += membrane_acc[0].own_values;
    } else {
      values += membrane_acc[t].own_values + bending_acc[t].own_values;
    }
  }
}

Eigen::VectorXd SheetAssembler::rest_strain_force_derivative(
    const Eigen::VectorXd& x, const Eigen::VectorXd& direction) const {
  const SheetElements& el = sheet_->elements();
  Eigen::VectorXd result = Eigen::VectorXd::Zero(dofs_.free_count());
  if (sheet_->bending() == BendingModel::kHinge) {
    for (size_t e = 0; e < el.hinges.size(); ++e) {
      if (direction[e] == 0.0) continue;
      const auto& h = el.hinges[e];
      const Vector12d local = direction[e] * hinge_rest_angle_force_derivative(
                                                 gather_positions<4>(el, x, h.vertices), h.weight);
      add_element_force<4>(el, dofs_, hinge_slots_, static_cast<int>(e), h, local, result);
    }
  } else {
    for (size_t e = 0; e < el.shape_operators.size(); ++e) {
      const Eigen::Vector3d d = direction.segment<3>(3 * e);
      if (d.isZero(0.0)) continue;
      const auto& s = el.shape_operators[e];
      const Vector18d local = shape_operator_rest_force_derivative(
          gather_positions<6>(el, x, s.vertices), s.rest, el.bending_stiffness, d);
      add_element_force<6>(el, dofs_, shape_slots_, static_cast<int>(e), s, local, result);
    }
  }
  return result;
}

}  // namespace modalfold
