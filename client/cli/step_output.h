#pragma once
/// The per-step figures of an extrapolation in the CLI's three forms: a JSON object per line
/// (--json), a CSV table (steps.csv) and a readable text table. One field list serves all
/// three, so the names match: the JSON object's snake_case keys, with the energy object
/// flattened to energy_membrane, energy_bending, energy_contact, energy_total in CSV.

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "core/common/status.h"
#include "core/folding/extrapolation.h"

namespace modalfold::cli {

/// {"step", "coefficient", "max_fold_angle_deg", "aimed_fold_angle_deg" (0 unless the
/// schedule ends at a measured angle), "energy": {"membrane", "bending",
/// "contact", "total"}, "max_in_plane_strain", "displacement_norm", "newton_iterations",
/// "residual", "converged", "stable", then "gradient_norm", "escaped_saddle",
/// "snapped", "contact_active", "min_distance", "seconds", "contact_seconds",
/// "coarse_newton_iterations" (docs/model.md, "Coarse starts"), and for a periodic sheet
/// "lattice_vector_0", "lattice_vector_1" as [x, y, z] [m]}.
nlohmann::ordered_json step_json(const StepRecord& step);

/// The CSV header row (no newline) and one data row (%.17g numbers, true/false); the lattice
/// vectors as lattice_vector_0_x … lattice_vector_1_z, nan when the sheet is not periodic.
std::string steps_csv_header();
std::string steps_csv_row(const StepRecord& step);

/// Text table for a terminal.
std::string step_table_header();
std::string step_table_row(const StepRecord& step);

/// "step_001.obj" for step 1 (`format` "obj" or "ply", see add_mesh_format_flag()).
std::string step_mesh_name(int step, const std::string& format = "obj");

/// Writes steps.csv row by row as steps arrive (flushed, so a crash keeps what was done).
class StepsCsvWriter {
 public:
  /// Creates `path` with the header row. INVALID_ARGUMENT if it cannot be created.
  static StatusOr<StepsCsvWriter> create(const std::string& path);
  Status append(const StepRecord& step);

 private:
  explicit StepsCsvWriter(std::string path) : path_(std::move(path)) {}
  std::string path_;
  std::ofstream out_;
};

}  // namespace modalfold::cli
