#include "client/cli/step_output.h"

#include <fmt/format.h>

#include <limits>

namespace modalfold::cli {
namespace {

constexpr const char* kLatticeKeys[2] = {"lattice_vector_0", "lattice_vector_1"};
constexpr const char* kAxisNames[3] = {"x", "y", "z"};

/// Depth-first (key, value) pairs with nested objects flattened as parent_child and 3-vectors
/// as parent_x, parent_y, parent_z.
void flatten(const nlohmann::ordered_json& object, const std::string& prefix,
             std::vector<std::pair<std::string, const nlohmann::ordered_json*>>& out) {
  for (const auto& [key, value] : object.items()) {
    const std::string name = prefix.empty() ? key : prefix + "_" + key;
    if (value.is_object()) {
      flatten(value, name, out);
    } else if (value.is_array() && value.size() == 3) {
      for (int a = 0; a < 3; ++a) out.emplace_back(name + "_" + kAxisNames[a], &value[a]);
    } else {
      out.emplace_back(name, &value);
    }
  }
}

/// The step's JSON with lattice columns whether or not the sheet is periodic (NaN without a
/// lattice), so that every CSV row has the header's columns.
nlohmann::ordered_json csv_fields(const StepRecord& step) {
  nlohmann::ordered_json json = step_json(step);
  const double none = std::numeric_limits<double>::quiet_NaN();
  for (const char* key : kLatticeKeys) {
    if (!json.contains(key)) json[key] = {none, none, none};
  }
  return json;
}

std::string csv_cell(const nlohmann::ordered_json& value) {
  if (value.is_boolean()) return value.get<bool>() ? "true" : "false";
  if (value.is_number_integer()) return std::to_string(value.get<long long>());
  if (value.is_number()) return fmt::format("{:.17g}", value.get<double>());
  if (value.is_null()) return "nan";  // JSON has no NaN; nlohmann stores it as null
  return value.dump();
}

}  // namespace

nlohmann::ordered_json step_json(const StepRecord& step) {
  nlohmann::ordered_json json;
  json["step"] = step.step;
  json["coefficient"] = step.coefficient;
  json["max_fold_angle_deg"] = step.max_fold_angle_deg;
  json["aimed_fold_angle_deg"] = step.aimed_fold_angle_deg;
  json["energy"] = {{"membrane", step.energy.membrane},
                    {"bending", step.energy.bending},
                    {"contact", step.energy.contact},
                    {"total", step.energy.total()}};
  json["max_in_plane_strain"] = step.max_in_plane_strain;
  json["displacement_norm"] = step.displacement_norm;
  json["newton_iterations"] = step.newton_iterations;
  json["residual"] = step.residual;
  json["converged"] = step.converged;
  json["stable"] = step.stable;
  json["gradient_norm"] = step.gradient_norm;
  json["escaped_saddle"] = step.escaped_saddle;
  json["snapped"] = step.snapped;
  json["contact_active"] = step.contact_active;
  json["min_distance"] = step.min_distance;
  json["seconds"] = step.seconds;
  json["contact_seconds"] = step.contact_seconds;
  json["coarse_newton_iterations"] = step.coarse_newton_iterations;
  if (step.lattice_vectors) {
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector3d& a = (*step.lattice_vectors)[k];
      json[kLatticeKeys[k]] = {a.x(), a.y(), a.z()};
    }
  }
  return json;
}

std::string steps_csv_header() {
  const nlohmann::ordered_json json = csv_fields(StepRecord{});
  std::vector<std::pair<std::string, const nlohmann::ordered_json*>> fields;
  flatten(json, "", fields);
  std::string header;
  for (const auto& [name, value] : fields) header += (header.empty() ? "" : ",") + name;
  return header;
}

std::string steps_csv_row(const StepRecord& step) {
  const nlohmann::ordered_json json = csv_fields(step);
  std::vector<std::pair<std::string, const nlohmann::ordered_json*>> fields;
  flatten(json, "", fields);
  std::string row;
  bool first = true;
  for (const auto& field : fields) {
    if (!first) row += ",";
    row += csv_cell(*field.second);
    first = false;
  }
  return row;
}

std::string step_table_header() {
  return fmt::format("{:>5} {:>12} {:>9} {:>12} {:>12} {:>12} {:>7} {:>5} {:>6}", "step",
                     "coefficient", "fold[deg]", "energy[J]", "bending[J]", "max strain", "newton",
                     "conv", "stable");
}

std::string step_table_row(const StepRecord& step) {
  return fmt::format("{:>5} {:>12.5g} {:>9.2f} {:>12.5g} {:>12.5g} {:>12.4g} {:>7} {:>5} {:>6}",
                     step.step, step.coefficient, step.max_fold_angle_deg, step.energy.total(),
                     step.energy.bending, step.max_in_plane_strain, step.newton_iterations,
                     step.converged ? "yes" : "NO", step.stable ? "yes" : "no");
}

std::string step_mesh_name(int step, const std::string& format) {
  return fmt::format("step_{:03d}.{}", step, format);
}

StatusOr<StepsCsvWriter> StepsCsvWriter::create(const std::string& path) {
  StepsCsvWriter writer(path);
  writer.out_.open(path, std::ios::binary | std::ios::trunc);
  if (!writer.out_) return invalid_argument("'" + path + "': cannot create");
  writer.out_ << steps_csv_header() << '\n' << std::flush;
  if (!writer.out_) return invalid_argument("'" + path + "': write failed");
  return writer;
}

Status StepsCsvWriter::append(const StepRecord& step) {
  out_ << steps_csv_row(step) << '\n' << std::flush;
  if (!out_) return {StatusCode::kResourceExhausted, "'" + path_ + "': write failed"};
  return Status::ok_status();
}

}  // namespace modalfold::cli
