#include "core/contact/potentials/periodic_image_contact.h"

#include "core/model/sheet.h"
#include "core/model/sheet_elements.h"

namespace modalfold {
namespace {

LatticeVectors rest_lattice(const Sheet& sheet) {
  return {sheet.spec().boundary.periodic->lattice_vector_0,
          sheet.spec().boundary.periodic->lattice_vector_1};
}

PeriodicPatch patch_of(const Sheet& sheet) {
  return make_periodic_patch(sheet.mesh().faces, sheet.reference_positions(),
                             sheet.elements().periodic_representative,
                             sheet.elements().lattice_offset, rest_lattice(sheet));
}

double activation_distance_of(const Sheet& sheet, const PeriodicPatch& patch,
                              const ContactOptions& options) {
  if (options.activation_distance > 0.0) return options.activation_distance;
  return default_activation_distance(ContactBody{patch.mesh, patch.rest_positions, std::nullopt},
                                     sheet.mean_edge_length());
}

}  // namespace

PeriodicImageContact::PeriodicImageContact(const Sheet& sheet, const ContactOptions& options,
                                           ContactHessian hessian)
    : patch_(patch_of(sheet)),
      patch_contact_(sheet, ContactBody{patch_.mesh, patch_.rest_positions, patch_.selection},
                     activation_distance_of(sheet, patch_, options), options.mode, hessian) {
  const std::optional<FreeLattice>& free = sheet.elements().free_lattice;
  const LatticeVectors lattice = rest_lattice(sheet);
  const size_t count = patch_.source.size();
  sources_.resize(count);
  offsets_.assign(count, Eigen::Vector3d::Zero());
  for (size_t p = 0; p < count; ++p) {
    const LatticeCopy& c = patch_.copy[p];
    sources_[p].push_back({patch_.source[p], 1.0});
    if (c == LatticeCopy{0, 0}) continue;
    if (!free) {
      offsets_[p] = c[0] * lattice[0] + c[1] * lattice[1];
      continue;
    }
    // i a0 + j a1 = Σ_m (i R(m,0) + j R(m,1)) (x_partner_m − x_representative_m).
    for (int m = 0; m < 2; ++m) {
      const double w = c[0] * free->reading(m, 0) + c[1] * free->reading(m, 1);
      if (w == 0.0) continue;
      sources_[p].push_back({free->partner[m], w});
      sources_[p].push_back({free->representative[m], -w});
    }
  }
}

Eigen::VectorXd PeriodicImageContact::patch_displacement(const Eigen::VectorXd& dx) const {
  Eigen::VectorXd out = Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(sources_.size()));
  for (size_t p = 0; p < sources_.size(); ++p) {
    for (const Source& s : sources_[p])
      out.segment<3>(3 * p) += s.weight * dx.segment<3>(3 * s.vertex);
  }
  return out;
}

Eigen::VectorXd PeriodicImageContact::patch_positions(const Eigen::VectorXd& x) const {
  Eigen::VectorXd out = patch_displacement(x);
  for (size_t p = 0; p < offsets_.size(); ++p) out.segment<3>(3 * p) += offsets_[p];
  return out;
}

void PeriodicImageContact::add_to_cell(const Eigen::VectorXd& patch_gradient,
                                       Eigen::VectorXd& gradient) const {
  for (size_t p = 0; p < sources_.size(); ++p) {
    for (const Source& s : sources_[p])
      gradient.segment<3>(3 * s.vertex) += s.weight * patch_gradient.segment<3>(3 * p);
  }
}

std::size_t PeriodicImageContact::hessian_entry_count(const Eigen::VectorXd& x) const {
  const Eigen::VectorXd y = patch_positions(x);
  std::vector<int> sources(sources_.size());
  for (size_t p = 0; p < sources_.size(); ++p) sources[p] = static_cast<int>(sources_[p].size());
  return patch_contact_.hessian_entry_count(y) + patch_contact_.hessian_entry_count(y, sources);
}

void PeriodicImageContact::add_derivatives(const Eigen::VectorXd& x, Eigen::VectorXd& gradient,
                                           std::vector<Eigen::Triplet<double>>& hessian) const {
  if (!active()) return;
  Eigen::VectorXd patch_gradient =
      Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(sources_.size()));
  std::vector<Eigen::Triplet<double>> patch_hessian;
  patch_contact_.add_derivatives(patch_positions(x), patch_gradient, patch_hessian);
  // Tᵀ g and Tᵀ H T, block row by block row (T acts alike on the three axes).
  add_to_cell(patch_gradient, gradient);
  // The patch's upper triangle mapped to the cell's, upper again (upper_hessian_entries.h):
  // an image below the diagonal swapped, one on it from an off-diagonal entry doubled.
  for (const auto& t : patch_hessian) {
    const int row_axis = t.row() % 3, col_axis = t.col() % 3;
    const bool mirrored = t.row() != t.col();
    for (const Source& r : sources_[static_cast<size_t>(t.row() / 3)]) {
      for (const Source& c : sources_[static_cast<size_t>(t.col() / 3)]) {
        const UpperImage image =
            upper_image(3 * r.vertex + row_axis, 3 * c.vertex + col_axis, mirrored);
        if (image.count == 0) continue;
        hessian.emplace_back(image.row, image.col, image.count * r.weight * c.weight * t.value());
      }
    }
  }
}

void PeriodicImageContact::add_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& gradient) const {
  if (!active()) return;
  Eigen::VectorXd patch_gradient =
      Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(sources_.size()));
  patch_contact_.add_gradient(patch_positions(x), patch_gradient);
  add_to_cell(patch_gradient, gradient);
}

}  // namespace modalfold
