#pragma once
/// Self-contact of a sheet (docs/model.md#contact): incremental-potential-contact log barrier on
/// point–triangle and edge–edge distances, active below d̂, with continuous collision
/// detection bounding every line-search step. Plugs into the static solver as an
/// ExtraPotential.

#include <memory>

#include "core/contact/potentials/barrier.h"
#include "core/solve/extra_potential.h"

namespace modalfold {

class Sheet;

enum class ContactMode {
  kOff,   ///< never
  kOn,    ///< barrier and CCD on every iteration
  kAuto,  ///< costs nothing until the broad phase finds primitives within a safety band
          ///< around d̂; then on for that step and while needed
};

struct ContactOptions {
  ContactMode mode = ContactMode::kAuto;
  /// d̂ [m]; 0 = derived from the mesh (a fraction of the mean edge length).
  double activation_distance = 0.0;
  /// A periodic cell also meets its translated images (periodic_image_contact.h); off leaves
  /// only the cell's self-contact, which lets it pass through its neighbours (for tests and
  /// benchmarks that compare the two).
  bool periodic_images = true;
};

/// Fraction of the sheet's own clearance at rest (the smallest distance between primitives
/// that share no vertex, in the reference state) that a derived d̂ may take: the band kAuto
/// watches (twice d̂) then stays within half of it, so no pair of the unfolded sheet is
/// active. A regular mesh's clearance (≈ 0.6 edge lengths) leaves the edge-length rule
/// (barrier.h) in charge; a mesh of slivers (cells 100 × 1 mm: 1 mm between rows, 34 mm of
/// mean edge) would otherwise start inside its own barrier, where Newton crawls
/// (docs/contact.md).
inline constexpr double kRestClearanceFraction = 0.25;

/// The sheet's clearance at rest: the smallest distance between two primitives that share
/// no vertex, in the reference state, when below `radius` [m]; `radius` otherwise.
double rest_clearance(const Sheet& sheet, double radius);

/// A derived d̂: `edge_fraction` of the mean edge length (barrier.h says why 0.1), lowered to
/// kRestClearanceFraction of the sheet's clearance at rest where that is smaller; 0 when
/// primitives without a shared vertex touch at rest. ContactOptions::activation_distance = 0
/// means this with kActivationFraction.
double default_activation_distance(const Sheet& sheet, double edge_fraction = kActivationFraction);

/// nullptr for kOff; otherwise the contact term for this sheet: self-contact, and for a
/// periodic sheet contact with its images too (unless options.periodic_images is off).
std::unique_ptr<ExtraPotential> make_contact_potential(const Sheet& sheet,
                                                       const ContactOptions& options);

}  // namespace modalfold
