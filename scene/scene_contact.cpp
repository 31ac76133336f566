#include "scene/scene_contact.h"

#include <cmath>

#include "core/contact/contact_potential.h"
#include "core/model/sheet.h"
#include "scene/field_error.h"

namespace modalfold::scene {
namespace {

/// Largest d̂ as a fraction of the mean edge length. A flat mesh's nearest pair of
/// primitives without a shared vertex is about 0.7 of an edge apart (a diagonal and the
/// opposite vertex), so from about half an edge neighbouring elements sit in the barrier at
/// rest and it holds the sheet flat (measured on the 20×20 sheet: d̂ = 2 cm on 1 cm edges left
/// mode 10 at 0.01° after two 10° steps), and a d̂ near the sheet's size makes every pair a
/// constraint (1 m: not one step in two minutes). The presets use 0.05-0.1.
constexpr double kMaxActivationEdgeFraction = 0.5;
/// Smallest d̂ given explicitly, as a fraction of the mean edge length: the barrier's stiffness
/// grows as 1/d̂² and its gaps approach the round-off of the coordinates (d̂ = 1e-300 m
/// overflowed the stiffness; 1e-12 m on 1 cm edges stalled at the first touch).
constexpr double kMinActivationEdgeFraction = 1e-6;

}  // namespace

Status check_contact(const v1::Contact& contact) {
  if (!v1::ContactMode_IsValid(contact.mode())) {
    return field_error("contact.mode",
                       fmt::format("unknown value {}", static_cast<int>(contact.mode())));
  }
  if (!std::isfinite(contact.activation_distance()) || contact.activation_distance() < 0) {
    return field_error(
        "contact.activation_distance",
        fmt::format("must be >= 0 [m] (0 = derived), got {}", contact.activation_distance()));
  }
  return {};
}

Status check_activation_distance(const v1::Contact& contact, const Sheet& sheet) {
  if (contact.activation_distance() <= 0.0) return {};
  const double mean_edge_length = sheet.mean_edge_length();
  const double floor = kMinActivationEdgeFraction * mean_edge_length;
  if (contact.activation_distance() < floor) {
    return field_error(
        "contact.activation_distance",
        fmt::format("must be 0 (derived) or at least {} x the mean edge length, {:.4g} m, got {} m "
                    "(a thinner barrier is stiffer than double precision resolves)",
                    kMinActivationEdgeFraction, floor, contact.activation_distance()));
  }
  const double limit = kMaxActivationEdgeFraction * mean_edge_length;
  if (contact.activation_distance() >= limit) {
    return field_error(
        "contact.activation_distance",
        fmt::format("must be below {} x the mean edge length, {:.4g} m, got {} m (neighbouring "
                    "elements would touch at rest)",
                    kMaxActivationEdgeFraction, limit, contact.activation_distance()));
  }
  if (contact.mode() == v1::CONTACT_MODE_OFF) return {};
  const double clearance = rest_clearance(sheet, contact.activation_distance());
  if (clearance < contact.activation_distance()) {
    return field_error("contact.activation_distance",
                       fmt::format("{} m is above the sheet's clearance at rest, {:.4g} m between "
                                   "primitives without a shared vertex: they would sit in the "
                                   "barrier unfolded (leave 0 to derive one below it)",
                                   contact.activation_distance(), clearance));
  }
  return {};
}

ContactOptions to_contact_options(const v1::Contact& contact) {
  ContactOptions out;
  switch (contact.mode()) {
    case v1::CONTACT_MODE_OFF:
      out.mode = ContactMode::kOff;
      break;
    case v1::CONTACT_MODE_ON:
      out.mode = ContactMode::kOn;
      break;
    default:
      out.mode = ContactMode::kAuto;
      break;
  }
  out.activation_distance = contact.activation_distance();
  return out;
}

}  // namespace modalfold::scene
