#include "core/contact/contact_potential.h"

#include <algorithm>
#include <cmath>

#include "core/contact/broad_phase/broad_phase.h"
#include "core/contact/potentials/periodic_image_contact.h"
#include "core/contact/potentials/self_contact_potential.h"
#include "core/model/sheet.h"

namespace modalfold {
namespace {

/// The clearance at rest of a body (rest_clearance's rule).
double body_rest_clearance(const ContactMesh& mesh, const Eigen::VectorXd& X, double radius) {
  const ContactCandidates near = box_candidates(mesh, X, radius);
  return std::sqrt(std::min(radius * radius, smallest_squared_distance(mesh, X, near)));
}

}  // namespace

ContactBody sheet_contact_body(const Sheet& sheet) {
  return {make_contact_mesh(sheet.vertex_count(), sheet.mesh().faces, sheet.topology().edges),
          sheet.reference_positions(), std::nullopt};
}

double rest_clearance(const Sheet& sheet, double radius) {
  const ContactBody body = sheet_contact_body(sheet);
  return body_rest_clearance(body.mesh, body.rest_positions, radius);
}

double default_activation_distance(const ContactBody& body, double mean_edge_length,
                                   double edge_fraction) {
  const double by_edges = edge_fraction * mean_edge_length;
  // Only a clearance below by_edges / kRestClearanceFraction can lower d̂.
  return std::min(by_edges,
                  kRestClearanceFraction * body_rest_clearance(body.mesh, body.rest_positions,
                                                               by_edges / kRestClearanceFraction));
}

double default_activation_distance(const Sheet& sheet, double edge_fraction) {
  return default_activation_distance(sheet_contact_body(sheet), sheet.mean_edge_length(),
                                     edge_fraction);
}

std::unique_ptr<ExtraPotential> make_contact_potential(const Sheet& sheet,
                                                       const ContactOptions& options) {
  if (options.mode == ContactMode::kOff) return nullptr;
  if (sheet.spec().boundary.periodic && options.periodic_images) {
    return std::make_unique<PeriodicImageContact>(sheet, options);
  }
  return std::make_unique<SelfContactPotential>(sheet, options);
}

}  // namespace modalfold
