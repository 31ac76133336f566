#include "server/admission.h"

#include <fmt/format.h>

#include <algorithm>
#include <thread>

namespace modalfold::server {
namespace {

Status over_cap(std::string_view field, std::string_view what, std::int64_t value, int cap,
                std::string_view flag) {
  return {
      StatusCode::kResourceExhausted,
      fmt::format("{}: {} {} exceed the server's limit of {} ({})", field, value, what, cap, flag)};
}

/// Vertices and faces a scene's mesh will have, known without building it (0 for files).
struct MeshCounts {
  std::int64_t vertices = 0;
  std::int64_t faces = 0;
};

MeshCounts mesh_counts(const v1::Mesh& mesh) {
  // Per cell: 2 triangles, or 4 around a centre vertex for the cross pattern.
  constexpr std::int64_t kFacesPerCell = 2;
  constexpr std::int64_t kFacesPerCrossCell = 4;
  // A disk of r rings: 1 + 3 r (r + 1) vertices, 6 r² triangles.
  constexpr std::int64_t kDiskFacesPerRingSquared = 6;
  MeshCounts counts;
  switch (mesh.source_case()) {
    case v1::Mesh::kInlineMesh:
      counts.vertices = mesh.inline_mesh().vertices_size() / 3;
      counts.faces = mesh.inline_mesh().faces_size() / 3;
      break;
    case v1::Mesh::kRectangle: {
      const auto& r = mesh.rectangle();
      const std::int64_t nx = std::max(r.nx(), 0), ny = std::max(r.ny(), 0);
      const bool cross = r.pattern() == "cross";
      counts.vertices = (nx + 1) * (ny + 1) + (cross ? nx * ny : 0);
      counts.faces = nx * ny * (cross ? kFacesPerCrossCell : kFacesPerCell);
      break;
    }
    case v1::Mesh::kDisk: {
      const std::int64_t rings = std::max(mesh.disk().resolution(), 0);
      counts.vertices = 1 + 3 * rings * (rings + 1);
      counts.faces = kDiskFacesPerRingSquared * rings * rings;
      break;
    }
    case v1::Mesh::kPath:
    case v1::Mesh::SOURCE_NOT_SET:
      break;
  }
  return counts;
}

}  // namespace

Admission::Admission(AdmissionLimits limits, MemoryBudget& budget)
    : limits_(limits), budget_(budget) {
  if (limits_.max_threads_per_job <= 0) {
    limits_.max_threads_per_job =
        std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  }
}

int Admission::clamp_threads(int requested) const {
  return std::clamp(requested, 1, limits_.max_threads_per_job);
}

Status Admission::cap_mode_count(std::string_view field, int count) const {
  if (count <= limits_.max_modes) return Status::ok_status();
  return over_cap(field, "modes (to reach the highest index asked for)", count, limits_.max_modes,
                  "--max-modes");
}

StatusOr<AppliedLimits> Admission::cap_newton(std::string_view field, NewtonOptions& newton,
                                              ModeOptions& mode_options) const {
  if (newton.max_iterations > limits_.max_newton_iterations) {
    return over_cap(field, "iterations", newton.max_iterations, limits_.max_newton_iterations,
                    "--max-newton-iterations");
  }
  AppliedLimits applied{newton.threads, clamp_threads(newton.threads)};
  newton.threads = applied.threads;
  mode_options.threads = clamp_threads(mode_options.threads);
  return applied;
}

StatusOr<AppliedLimits> Admission::cap(ModesPlan& plan) const {
  ModeOptions& options = plan.options;
  if (options.count > limits_.max_modes) {
    return over_cap("count", "modes", options.count, limits_.max_modes, "--max-modes");
  }
  AppliedLimits applied{options.threads, clamp_threads(options.threads)};
  options.threads = applied.threads;
  return applied;
}

StatusOr<AppliedLimits> Admission::cap(ExtrapolationPlan& plan) const {
  ExtrapolationRequest& request = plan.request;
  MODALFOLD_RETURN_IF_ERROR(cap_mode_count("modes", plan.mode_options.count));
  if (request.steps > limits_.max_steps) {
    return over_cap("schedule.steps", "steps", request.steps, limits_.max_steps, "--max-steps");
  }
  return cap_newton("solver.newton_max_iterations", request.newton, plan.mode_options);
}

StatusOr<AppliedLimits> Admission::cap(DesignPlan& plan) const {
  DesignOptions& options = plan.options;
  MODALFOLD_RETURN_IF_ERROR(cap_mode_count("spec.modes", plan.mode_options.count));
  if (options.max_iterations > limits_.max_design_iterations) {
    return over_cap("spec.max_iterations", "iterations", options.max_iterations,
                    limits_.max_design_iterations, "--max-design-iterations");
  }
  return cap_newton("spec.solver.newton_max_iterations", options.newton, plan.mode_options);
}

Status Admission::check_scene(const v1::Scene& scene) const {
  const MeshCounts counts = mesh_counts(scene.mesh());
  // A mesh over a size limit is bad input, as one over --max-vertices is.
  if (counts.faces > limits_.max_faces) {
    return invalid_argument(fmt::format("mesh: {} faces exceed the limit of {} (--max-faces)",
                                        counts.faces, limits_.max_faces));
  }
  const std::int64_t bytes = session_bytes(counts.vertices, counts.faces);
  if (bytes > budget_.total()) {
    return {StatusCode::kResourceExhausted,
            fmt::format("mesh: a session of {} vertices and {} faces needs an estimated {}; the "
                        "server's budget is {} (--max-memory)",
                        counts.vertices, counts.faces, format_bytes(bytes),
                        format_bytes(budget_.total()))};
  }
  return {};
}

StatusOr<MemoryReservationPtr> Admission::reserve_session(const v1::Scene& scene,
                                                          const std::string& tenant,
                                                          const AdmissionWait& wait) {
  const MeshCounts counts = mesh_counts(scene.mesh());
  return reserve(session_bytes(counts.vertices, counts.faces), {"CreateSession", tenant}, wait);
}

StatusOr<MemoryReservationPtr> Admission::reserve(std::int64_t bytes, const MemoryClaim& claim,
                                                  const AdmissionWait& wait) {
  auto parts = reserve_parts({bytes}, claim, wait);
  if (!parts.ok()) return parts.status();
  return parts->front();
}

StatusOr<std::vector<MemoryReservationPtr>> Admission::reserve_parts(
    const std::vector<std::int64_t>& parts, const MemoryClaim& claim, const AdmissionWait& wait) {
  const auto until = std::min(wait.until, std::chrono::steady_clock::now() + kMaxAdmissionWait);
  return budget_.reserve_parts(parts, claim, until, wait.give_up);
}

}  // namespace modalfold::server
