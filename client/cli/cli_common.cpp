#include "client/cli/cli_common.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <charconv>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <limits>

#include "client/embedded_client.h"
#include "client/rpc_status.h"
#include "core/material/material.h"
#include "core/modes/strain_space_mode.h"
#include "scene/run_defaults.h"
#include "scene/scene_json.h"

namespace modalfold::cli {
namespace {

volatile std::sig_atomic_t g_interrupted = 0;

extern "C" void on_sigint(int) {
  g_interrupted = 1;
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C ends the process at once
}

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

std::vector<std::string> split_commas(const std::string& text) {
  std::vector<std::string> parts;
  std::string::size_type start = 0;
  while (true) {
    const auto comma = text.find(',', start);
    parts.push_back(
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return parts;
}

/// The scene's isotropic material, created with the paper's defaults when the scene has none.
v1::IsotropicMaterial* isotropic_material(v1::Scene& scene) {
  if (!scene.has_material()) {
    const IsotropicMaterial defaults;  // core's defaults are the paper's values
    v1::IsotropicMaterial* material = scene.mutable_material()->mutable_isotropic();
    material->set_youngs_modulus(defaults.youngs_modulus);
    material->set_poisson_ratio(defaults.poisson_ratio);
    material->set_thickness(defaults.thickness);
    material->set_density(defaults.density);
  }
  return scene.material().has_isotropic() ? scene.mutable_material()->mutable_isotropic() : nullptr;
}

Status apply_overrides(const SceneFlags& flags, v1::Scene& scene) {
  if (flags.youngs || flags.poisson || flags.thickness || flags.density) {
    v1::IsotropicMaterial* iso = isotropic_material(scene);
    if (iso == nullptr) {
      // Orthotropic: thickness and density carry over, the isotropic constants do not.
      if (flags.youngs) return invalid_argument("--youngs: the scene's material is orthotropic");
      if (flags.poisson) return invalid_argument("--poisson: the scene's material is orthotropic");
      v1::OrthotropicMaterial* ortho = scene.mutable_material()->mutable_orthotropic();
      if (flags.thickness) ortho->set_thickness(*flags.thickness);
      if (flags.density) ortho->set_density(*flags.density);
    } else {
      if (flags.youngs) iso->set_youngs_modulus(*flags.youngs);
      if (flags.poisson) iso->set_poisson_ratio(*flags.poisson);
      if (flags.thickness) iso->set_thickness(*flags.thickness);
      if (flags.density) iso->set_density(*flags.density);
    }
  }
  if (flags.bending == "hinge") scene.set_bending(v1::BENDING_MODEL_HINGE);
  if (flags.bending == "shape-operator") scene.set_bending(v1::BENDING_MODEL_SHAPE_OPERATOR);
  if (flags.quality == "draft") scene.mutable_solver()->set_quality(v1::QUALITY_DRAFT);
  if (flags.quality == "balanced") scene.mutable_solver()->set_quality(v1::QUALITY_BALANCED);
  if (flags.quality == "precise") scene.mutable_solver()->set_quality(v1::QUALITY_PRECISE);
  if (flags.contact == "off") scene.mutable_contact()->set_mode(v1::CONTACT_MODE_OFF);
  if (flags.contact == "on") scene.mutable_contact()->set_mode(v1::CONTACT_MODE_ON);
  if (flags.contact == "auto") scene.mutable_contact()->set_mode(v1::CONTACT_MODE_AUTO);
  if (flags.threads) scene.mutable_solver()->set_threads(*flags.threads);
  return Status::ok_status();
}

/// A check on the number in `text`; empty result = accepted.
CLI::Validator number_check(bool (*accept)(double), const std::string& requirement) {
  return CLI::Validator(
      [accept, requirement](std::string& text) -> std::string {
        double value = 0;
        const char* end = text.data() + text.size();
        const auto [ptr, ec] = std::from_chars(text.data(), end, value);
        if (ec != std::errc() || ptr != end) return "expected a number, got '" + text + "'";
        if (!accept(value)) return "must be " + requirement + ", got " + text;
        return {};
      },
      requirement);
}

}  // namespace

const CLI::Validator kPositive =
    number_check([](double v) { return v > 0 && std::isfinite(v); }, "> 0");
const CLI::Validator kNonNegative =
    number_check([](double v) { return v >= 0 && std::isfinite(v); }, ">= 0");
const CLI::Validator kMeasuredFoldAngle =
    number_check([](double v) { return v > 0 && v < kMaxMeasuredFoldDeg; },
                 fmt::format("in (0, {}) (a measured fold angle)", kMaxMeasuredFoldDeg));
const CLI::Validator kLinearisedFoldAngle =
    number_check([](double v) { return v > 0 && v < kMaxLinearisedFoldDeg; },
                 fmt::format("in (0, {})", kMaxLinearisedFoldDeg));
const CLI::Validator kDeadline =
    number_check([](double v) { return v > 0 && v <= kMaxDeadlineSeconds; },
                 fmt::format("in (0, {}] seconds", kMaxDeadlineSeconds));

CallDeadlines call_deadlines(double seconds) {
  const auto each = std::chrono::milliseconds(std::llround(seconds * 1000.0));
  // A deadline below a millisecond is still a deadline, not "none".
  const auto at_least = std::max(each, std::chrono::milliseconds(1));
  return {.unary = at_least, .stream = at_least};
}

int modes_to_fold(int available, int highest, int plan_count) {
  return std::min(available,
                  std::max(highest + 1, plan_count > 0 ? plan_count : scene::kDefaultModeCount));
}

int fail(const Status& status) {
  print_error(status.message());
  return exit_code_for(status);
}

int exit_code_for(const Status& status) {
  if (status.ok()) return kExitOk;
  switch (status.code()) {
    case StatusCode::kUnavailable:
      return kExitUnreachable;
    case StatusCode::kInvalidArgument:
    case StatusCode::kNotFound:
    case StatusCode::kAlreadyExists:
    case StatusCode::kUnauthenticated:  // a token the server refuses: the caller's input
      return kExitBadInput;
    case StatusCode::kCancelled:
      return interrupted() ? kExitInterrupted : kExitFailure;
    default:
      return kExitFailure;
  }
}

void print_error(const std::string& message) {
  std::string line = message;
  std::replace(line.begin(), line.end(), '\n', ' ');
  std::replace(line.begin(), line.end(), '\r', ' ');
  std::cout.flush();
  std::cerr << "modalfold: " << line << std::endl;
}

void add_mass_flag(CLI::App& command, std::string& mass) {
  command.add_option("--mass", mass, "Mass model of the modes: lumped (default) or none")
      ->check(CLI::IsMember({"lumped", "none"}));
}

void add_connection_flags(CLI::App& command, ConnectionFlags& flags, bool scene_command) {
  command.footer(kExitStatusHelp);
  CLI::Option* server =
      command.add_option("--server", flags.server,
                         "Server address host:port (default: an embedded in-process server)");
  command.add_option("--token-file", flags.token_file, "File with a bearer token for --server")
      ->needs(server);
  command
      .add_option("--tls-ca", flags.tls_ca, "PEM file of CA certificates: use TLS with --server")
      ->needs(server);
  command
      .add_option("--deadline", flags.deadline_seconds,
                  "Give up on any call to the server that takes longer than SECONDS (default 30 "
                  "for a request, 600 for a stream; a job watch reconnects, see docs/cli.md)")
      ->check(kDeadline);
  command
      .add_option("--data-dir", flags.data_dir,
                  "Embedded server: keep sessions in this folder (default: in memory)")
      ->excludes(server);
  command
      .add_option("--max-vertices", flags.max_vertices,
                  "Embedded server: largest mesh accepted, in vertices (default 100000)")
      ->check(CLI::Range(3, std::numeric_limits<int>::max()))
      ->excludes(server);
  if (scene_command) {
    command.add_flag("--keep-session", flags.keep_session,
                     "Leave the scene's session on the server (kept anyway with --data-dir)");
  }
  command.add_flag("-q,--quiet", flags.quiet, "No progress output");
}

StatusOr<Client> connect(const ConnectionFlags& flags) {
  if (flags.server.empty()) {
    EmbeddedOptions options;
    options.data_dir = flags.data_dir;
    options.max_vertices = flags.max_vertices;
    if (flags.deadline_seconds) options.deadlines = call_deadlines(*flags.deadline_seconds);
    return start_embedded_client(options);
  }
  RemoteOptions options;
  options.address = flags.server;
  options.token_file = flags.token_file;
  options.tls_ca_file = flags.tls_ca;
  if (flags.deadline_seconds) options.deadlines = call_deadlines(*flags.deadline_seconds);
  return Client::connect_remote(options);
}

void add_scene_flags(CLI::App& command, SceneFlags& flags) {
  command.add_option("scene", flags.path, "Scene JSON file, or a mesh file (.obj, .ply)")
      ->required();
  command.add_option("--youngs", flags.youngs, "Young's modulus [Pa] (default 4e6)");
  command.add_option("--poisson", flags.poisson, "Poisson ratio (default 0.2)");
  command.add_option("--thickness", flags.thickness, "Sheet thickness [m] (default 1e-3)");
  command.add_option("--density", flags.density, "Density [kg/m^3] (default 500)");
  command.add_option("--bending", flags.bending, "Bending model (default hinge)")
      ->check(CLI::IsMember({"hinge", "shape-operator"}));
  command.add_option("--quality", flags.quality, "Solver preset (default balanced)")
      ->check(CLI::IsMember({"draft", "balanced", "precise"}));
  command.add_option("--contact", flags.contact, "Self-contact (default auto)")
      ->check(CLI::IsMember({"off", "on", "auto"}));
  command.add_option("--threads", flags.threads, "Solver threads (0 = preset)")
      ->check(kNonNegative);
}

StatusOr<v1::Scene> load_scene(const SceneFlags& flags) {
  namespace fs = std::filesystem;
  const fs::path path(flags.path);
  const std::string extension = lower(path.extension().string());
  std::error_code error;
  if (!fs::is_regular_file(path, error)) {
    return not_found("'" + flags.path + "': no such file");
  }
  v1::Scene scene;
  if (extension == ".obj" || extension == ".ply") {
    scene.mutable_mesh()->set_path(fs::absolute(path).lexically_normal().string());
    scene.set_bending(v1::BENDING_MODEL_HINGE);
    isotropic_material(scene);
  } else {
    StatusOr<v1::Scene> read = scene::read_scene_file(flags.path);
    if (!read.ok()) return read.status();
    scene = std::move(*read);
    if (scene.mesh().source_case() == v1::Mesh::kPath) {
      const fs::path mesh_path(scene.mesh().path());
      if (mesh_path.is_relative()) {
        const fs::path folder = fs::absolute(path).parent_path();
        scene.mutable_mesh()->set_path((folder / mesh_path).lexically_normal().string());
      }
    }
  }
  if (scene.name().empty()) scene.set_name(path.stem().string());
  MODALFOLD_RETURN_IF_ERROR(apply_overrides(flags, scene));
  return scene;
}

void install_interrupt_handler() { std::signal(SIGINT, on_sigint); }
bool interrupted() { return g_interrupted != 0; }

namespace {

/// The comma-separated values of `text`, each parsed whole by from_chars; `what` ends the
/// message naming a part that is not one.
template <class T>
StatusOr<std::vector<T>> parse_list(const std::string& text, const std::string& flag,
                                    const std::string& what) {
  std::vector<T> values;
  for (const std::string& part : split_commas(text)) {
    T value = 0;
    const char* end = part.data() + part.size();
    const auto [ptr, ec] = std::from_chars(part.data(), end, value);
    if (part.empty() || ec != std::errc() || ptr != end) {
      return invalid_argument(flag + ": '" + part + "' is not " + what);
    }
    values.push_back(value);
  }
  return values;
}

}  // namespace

StatusOr<std::vector<int>> parse_int_list(const std::string& text, const std::string& flag) {
  return parse_list<int>(text, flag, "an integer (expected e.g. 6,7,9)");
}

StatusOr<std::vector<double>> parse_double_list(const std::string& text, const std::string& flag,
                                                int count) {
  StatusOr<std::vector<double>> parsed = parse_list<double>(text, flag, "a number");
  if (!parsed.ok()) return parsed.status();
  const std::vector<double>& values = *parsed;
  if (count > 0 && static_cast<int>(values.size()) != count) {
    return invalid_argument(flag + ": expected " + std::to_string(count) +
                            " comma-separated numbers, got " + std::to_string(values.size()));
  }
  return values;
}

}  // namespace modalfold::cli
