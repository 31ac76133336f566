#pragma once
/// The self-contact term behind make_contact_potential (contact_potential.h): energy
/// κ Σ b(d²) over the active constraints of contact_constraints.h (barrier.h for b, d̂ and κ),
/// its gradient and Hessian (per-constraint PSD projection, exact once Newton settles: see
/// ContactHessian), max_step by additive CCD (ccd.h) over the broad phase's candidates
/// (broad_phase.h) that cheap bounds do not keep beyond d̂ on the whole step (moving
/// bounding spheres, bounding_sphere.h; the axis through the centres, separating_axis.h),
/// and min_distance over the kept candidates (infinity when none is within their reach, or
/// when the height-field certificate clears the band). Declared here so that tests and
/// benchmarks can see its state (κ, d̂, constraints); the solver only uses the
/// ExtraPotential interface. Not thread-safe: the const methods refill a cache.
///
/// In kAuto mode the term stays off until some pair comes within kActivationBand d̂. While
/// off it still bounds every step by CCD against d̂, so that no pair crosses into the barrier
/// unseen, and it skips pair searches wherever a certificate shows the sheet far from itself
/// (the height-field certificate, the broad phase's clearance, the relative-motion tree).
/// Mirror-plane gaps are barrier terms like pair distances; on a periodic cell the term acts on
/// the patch of images (periodic_image_contact.h). docs/contact.md walks through the bands and
/// certificates and keeps the measurements behind the constants below.

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "core/contact/broad_phase/broad_phase.h"
#include "core/contact/ccd/bounding_sphere.h"
#include "core/contact/certificates/height_field_certificate.h"
#include "core/contact/certificates/relative_motion_tree.h"
#include "core/contact/contact_potential.h"
#include "core/contact/potentials/contact_constraints.h"
#include "core/contact/potentials/mirror_plane_contact.h"
#include "core/contact/potentials/periodic_patch.h"
#include "core/contact/potentials/step_memory.h"

namespace modalfold {

/// Band (in units of d̂) within which kAuto switches the barrier on.
inline constexpr double kActivationBand = 2.0;
/// Extra reach of the kept candidate lists (in units of d̂) while the term is on.
inline constexpr double kCandidateMargin = 2.0;
/// The same while kAuto has the term off, larger: it is the slack that lets the
/// relative-motion tree keep the lists (R − ξ: 5 d̂ for a step swept against d̂, 4 d̂ for an
/// update at the band). Smaller margins make the tree work much harder, larger ones fill the
/// lists with the second ring of neighbours (docs/contact.md).
inline constexpr double kOffCandidateMargin = 4.0;
/// Room (in units of d̂) between the distance a step is certified at and the band an update
/// needs, for the line search's states, which lie on the step only up to rounding (a state
/// within half of it, times d̂, of the step counts as on it): far above rounding, and far
/// below the certificate's usual margin.
inline constexpr double kStepCertificateSlack = 0.1;
/// Largest share of the sheet's vertices that the height-field certificate may leave thin
/// (their pairs then searched by a query restricted to them, box_candidates_involving):
/// beyond, that query saves little against the broad phase's own search.
inline constexpr double kMaxThinFraction = 0.25;
/// Work allowed to the relative-motion tree per primitive of the sheet (node and primitive
/// pair tests, relative_motion_tree.h) before a search at the state is cheaper: a grid
/// search visits some 50 box pairs per primitive on a folded sheet.
inline constexpr double kRelativeMotionVisitsPerPrimitive = 4.0;
/// Fraction of the CCD time of impact taken as the largest step.
inline constexpr double kStepSafety = 0.8;

/// The barrier Hessian handed to the solver: each constraint's 12×12 block clamped to its
/// PSD part (IPC's choice: every Newton step is a descent step, at the price of linear
/// convergence near the solution, where the clamped geometric stiffness κ b′ ∇²d² matters
/// against a soft sheet's bending stiffness), or the exact one (quadratic convergence near a
/// stable solution; the solver's diagonal shift handles indefiniteness further away).
enum class ContactHessian { kProjected, kExact, kAdaptive };
/// kAdaptive: projected, but exact once an update's state is within kExactHessianMotion d̂ of
/// the previous update's (the Newton iteration has settled; the exact Hessian restores
/// quadratic convergence where the projection only gives a linear rate). The value is the
/// fewest Newton iterations that still reach the same states as a strict threshold
/// (docs/contact.md).
inline constexpr double kExactHessianMotion = 0.3;

/// The primitives a contact term acts on, with their rest positions, and which candidate
/// pairs carry barrier terms (all when no selection is set).
struct ContactBody {
  ContactMesh mesh;
  Eigen::VectorXd rest_positions;
  std::optional<PeriodicPairSelection> selection;
};

/// The sheet's own mesh as a body.
ContactBody sheet_contact_body(const Sheet& sheet);

/// default_activation_distance's rule (contact_potential.h) for a body of a sheet with this
/// mean edge length: the edge fraction, lowered by the body's clearance at rest.
double default_activation_distance(const ContactBody& body, double mean_edge_length,
                                   double edge_fraction = kActivationFraction);

class SelfContactPotential final : public ExtraPotential {
 public:
  /// On the sheet's own mesh.
  SelfContactPotential(const Sheet& sheet, const ContactOptions& options,
                       ContactHessian hessian = ContactHessian::kAdaptive);
  /// On `body`, with the sheet's stiffness scale (κ) and mirror planes (on the body's first
  /// vertices, which must be the sheet's own).
  SelfContactPotential(const Sheet& sheet, ContactBody body, double activation_distance,
                       ContactMode mode, ContactHessian hessian = ContactHessian::kAdaptive);

  bool update(const Eigen::VectorXd& x) override;
  bool active() const override { return active_; }
  double energy(const Eigen::VectorXd& x) const override;
  void add_derivatives(const Eigen::VectorXd& x, Eigen::VectorXd& gradient,
                       std::vector<Eigen::Triplet<double>>& hessian) const override;
  void add_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& gradient) const override;
  std::size_t hessian_entry_count(const Eigen::VectorXd& x) const override;
  /// At least as many entries as the upper triangle's once each entry of vertices (a, b)
  /// becomes sources[a] × sources[b] entries (a periodic patch mapped onto its cell,
  /// periodic_image_contact.h).
  std::size_t hessian_entry_count(const Eigen::VectorXd& x, const std::vector<int>& sources) const;
  double max_step(const Eigen::VectorXd& x, const Eigen::VectorXd& dx) const override;
  double min_distance() const override { return min_distance_; }
  PotentialAdaptation adaptation() const override { return {kappa_, previous_min_distance_}; }
  void restore(const PotentialAdaptation& adaptation) override {
    kappa_ = adaptation.stiffness;
    previous_min_distance_ = adaptation.previous_min_distance;
  }

  ContactMode mode() const { return mode_; }
  double activation_distance() const { return dhat_; }
  double stiffness() const { return kappa_; }
  double max_stiffness() const { return kappa_max_; }
  /// Constraints (distinct, active) at the last update.
  const std::vector<ContactConstraint>& constraints() const { return constraints_; }
  const ContactBroadPhase& broad_phase() const { return broad_; }
  /// Whether kAuto may certify a state or step far without a pair search (the height-field
  /// and motion certificates, default true), and whether the kept lists may serve on by the
  /// relative-motion tree; false gives the always-search reference the
  /// certificates are tested against.
  void set_far_certificate(bool enabled) { far_certificate_ = enabled; }

 private:
  /// The constraints at x: the last update's when x is that state, the last trial's when x
  /// is that one, else rebuilt into the trial cache (with a fresh candidate search when the
  /// kept lists do not cover x).
  const std::vector<ContactConstraint>& constraints_at(const Eigen::VectorXd& x) const;

  /// The pairs the height-field certificate leaves to check at x (dx == nullptr) or on the
  /// path x + t dx within `distance`: none when it clears everything, those of its thin
  /// vertices when the projection embeds the sheet with few of them, nullopt otherwise.
  std::optional<ContactCandidates> pairs_left_by_height_field(const Eigen::VectorXd& x,
                                                              const Eigen::VectorXd* dx,
                                                              double distance) const;
  /// Whether the kept lists hold every pair within `distance` at x (dx == nullptr) or on the
  /// path x + t dx by the relative-motion tree, although the motion since their build is
  /// too large for the uniform bound (only asked while kAuto has the term off).
  bool lists_hold_by_relative_motion(const Eigen::VectorXd& x, const Eigen::VectorXd* dx,
                                     double distance) const;
  /// The constraints of `candidates` at x (those the selection keeps) and, in
  /// `min_distance`, their smallest distance.
  std::vector<ContactConstraint> constraints_of(const ContactCandidates& candidates,
                                                const Eigen::VectorXd& x,
                                                double& min_distance) const;
  /// kStepSafety times the smallest CCD time over the candidates (1 if none is reached).
  /// Keeps the pairs of a swept search that can come within `gap` on x + t dx, by the
  /// moving spheres (kSweptKeepGapFactor in the .cpp says why that loses nothing).
  SweptPairFilter near_on_path(const Eigen::VectorXd& x, const Eigen::VectorXd& dx,
                               double gap) const;
  double time_of_impact(const Eigen::VectorXd& x, const Eigen::VectorXd& dx, double xi,
                        const ContactCandidates& candidates) const;

  ContactMode mode_;
  ContactHessian hessian_;
  double dhat_;
  double band_;
  ContactBroadPhase broad_;
  HeightFieldCertificate height_field_;  ///< after broad_: built from its mesh
  /// Patches of the sheet at rest, referred to the broad phase's latest build (a cache).
  mutable RelativeMotionTree relative_tree_;
  mutable int relative_tree_build_ = 0;  ///< the broad phase build it refers to (0: none)
  MirrorPlaneContact mirror_;
  std::optional<PeriodicPairSelection> selection_;
  std::vector<double> rest_edge_length2_;
  double kappa_;
  double kappa_max_;

  bool active_ = false;
  bool updated_ = false;
  bool exact_hessian_ = false;  ///< the Hessian the last update chose
  bool far_certificate_ = true;
  Eigen::VectorXd x_update_;
  std::vector<ContactConstraint> constraints_;
  double min_distance_;
  double previous_min_distance_;
  /// The constraints constraints_at built last away from the update's state (a line-search
  /// trial), where, and the smallest distance over the candidates measured there: the
  /// update at that state (the accepted trial) takes them over when that distance is below
  /// d̂, as every candidate set covering d̂ then gives the same constraints and minimum.
  mutable Eigen::VectorXd x_trial_;
  mutable std::vector<ContactConstraint> trial_constraints_;
  mutable double trial_min_distance_ = 0.0;
  /// The last swept search, and the last steps certified far and held by the tree, at
  /// band + kStepCertificateSlack d̂ (a cache: the interface's const methods refill it).
  mutable ContactStepMemory steps_;
  /// Moving bounding spheres of the faces and edges on the path time_of_impact is checking.
  mutable MovingSphereCache<3> face_spheres_;
  mutable MovingSphereCache<2> edge_spheres_;
};

}  // namespace modalfold
