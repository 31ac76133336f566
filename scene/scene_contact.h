#pragma once
/// Scene contact settings → core's ContactOptions (docs/model.md#contact). Mode unspecified = auto.

#include "core/common/status.h"
#include "core/contact/contact_potential.h"
#include "modalfold/v1/scene.pb.h"

namespace modalfold::scene {

/// "contact.mode: unknown value 8", "contact.activation_distance: must be >= 0 ...".
Status check_contact(const v1::Contact& contact);
/// Once the sheet exists: a given d̂ must stay below kMaxActivationEdgeFraction of the mean
/// edge length (see scene_contact.cpp) and below the sheet's clearance at rest (the smallest
/// distance between primitives without a shared vertex: pairs closer than d̂ would sit in
/// the barrier at rest; not checked with contact off).
Status check_activation_distance(const v1::Contact& contact, const Sheet& sheet);
/// Expects check_contact() to have passed.
ContactOptions to_contact_options(const v1::Contact& contact);

}  // namespace modalfold::scene
