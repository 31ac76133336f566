#pragma once
/// What every `modalfold` subcommand shares: connection flags (remote or embedded server),
/// the SCENE argument with its override flags, the exit-code policy and Ctrl-C handling.

#include <CLI/CLI.hpp>
#include <memory>
#include <optional>
#include <string>

#include "client/client.h"
#include "core/common/status.h"
#include "modalfold/v1/scene.pb.h"

namespace modalfold::cli {

/// Exit codes (documented in --help and docs/cli.md).
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;      ///< numerical failure, other server errors
inline constexpr int kExitBadInput = 2;     ///< bad flags, INVALID_ARGUMENT, NOT_FOUND, token
inline constexpr int kExitUnreachable = 3;  ///< UNAVAILABLE: not reached, or shutting down
inline constexpr int kExitInterrupted = 130;

/// The exit-status paragraph of every --help.
inline constexpr char kExitStatusHelp[] = R"(Exit status:
  0    success
  1    numerical failure, a failed job, or another server error
  2    bad input: bad flags, invalid scene (INVALID_ARGUMENT), NOT_FOUND, refused token
       (UNAUTHENTICATED), unreadable file, a job failed on INVALID_ARGUMENT
  3    the server could not be reached (--server)
  130  interrupted (Ctrl-C)
Errors are reported as one line on stderr: "modalfold: <message>".
Without --server an embedded in-process server is used. See docs/cli.md.)";

/// The exit code a failed Status gets.
int exit_code_for(const Status& status);

/// Prints the one error line `modalfold: <message>` on stderr (newlines folded).
void print_error(const std::string& message);

/// Reports a failed Status as its error line and returns its exit code.
int fail(const Status& status);

/// --server, --token-file, --tls-ca, --deadline, --data-dir, --quiet: on every subcommand.
struct ConnectionFlags {
  std::string server;  ///< empty = embedded in-process server
  std::string token_file;
  std::string tls_ca;
  /// Seconds each call to the server may take (requests and streams alike); unset = the
  /// client's defaults (CallDeadlines).
  std::optional<double> deadline_seconds;
  std::string data_dir;       ///< embedded server's store; empty = in memory
  int max_vertices = 0;       ///< embedded server's mesh limit; 0 = its default
  bool keep_session = false;  ///< leave the scene's session on the server
  bool quiet = false;
};
/// `scene_command`: also --keep-session (for subcommands that create a session).
void add_connection_flags(CLI::App& command, ConnectionFlags& flags, bool scene_command);

/// Flag value checks with short messages ("must be > 0, got -3"); CLI11 prefixes the flag.
extern const CLI::Validator kPositive;
extern const CLI::Validator kNonNegative;
/// --max-fold-angle (measured, below a half turn) and --max-linearised-angle (below a full turn).
extern const CLI::Validator kMeasuredFoldAngle;
extern const CLI::Validator kLinearisedFoldAngle;
/// --deadline: positive and at most kMaxDeadlineSeconds.
extern const CLI::Validator kDeadline;
/// A week: longer than any computation the daemon admits, and far inside what a deadline's
/// clock arithmetic holds (a larger number would overflow it).
inline constexpr double kMaxDeadlineSeconds = 7 * 24 * 3600.0;

/// The deadlines of `--deadline SECONDS`: every call, unary or streamed, gets SECONDS.
CallDeadlines call_deadlines(double seconds);

/// Modes a command computes before it folds mode `highest`: the scene's RunPlan.mode_count
/// (`plan_count`, 0 = scene::kDefaultModeCount), at least highest + 1, at most `available`.
int modes_to_fold(int available, int highest, int plan_count);

/// Opens the remote connection or starts the embedded server.
StatusOr<Client> connect(const ConnectionFlags& flags);

/// The SCENE argument and the flags that override the scene's material, model and solver.
struct SceneFlags {
  std::string path;
  std::optional<double> youngs;
  std::optional<double> poisson;
  std::optional<double> thickness;
  std::optional<double> density;
  std::string bending;  ///< "" | hinge | shape-operator
  std::string quality;  ///< "" | draft | balanced | precise
  std::string contact;  ///< "" | off | on | auto
  std::optional<int> threads;
};
void add_scene_flags(CLI::App& command, SceneFlags& flags);

/// --mass of a command that computes modes: lumped (the default) or none.
void add_mass_flag(CLI::App& command, std::string& mass);

/// A subcommand on SCENE (`modalfold NAME SCENE ...`) with its scene flags registered, and
/// its flags, shared with the run callback. `Flags` holds the scene flags as `scene`.
template <class Flags>
struct SceneCommand {
  CLI::App* app = nullptr;
  std::shared_ptr<Flags> flags;
};
template <class Flags>
SceneCommand<Flags> add_scene_command(CLI::App& parent, const std::string& name,
                                      const std::string& description) {
  SceneCommand<Flags> command{parent.add_subcommand(name, description), std::make_shared<Flags>()};
  add_scene_flags(*command.app, command.flags->scene);
  return command;
}

/// Reads SCENE: a scene JSON file, or a mesh file (.obj/.ply) that becomes a default scene
/// (isotropic Y = 4 MPa, nu = 0.2, h = 1 mm, rho = 500 kg/m^3, hinge bending). A relative
/// mesh path in a scene file is made absolute against the scene file's folder; an empty
/// name becomes the file's stem. Then applies the override flags.
StatusOr<v1::Scene> load_scene(const SceneFlags& flags);

/// Ctrl-C: the first SIGINT sets a flag that progress callbacks poll to cancel the running
/// call cleanly; a second one kills the process the default way.
void install_interrupt_handler();
bool interrupted();

/// "6,7,9" → {6, 7, 9}; errors name `flag`.
StatusOr<std::vector<int>> parse_int_list(const std::string& text, const std::string& flag);
/// "0.1,0.2,0.3" → numbers; exactly `count` of them when count > 0.
StatusOr<std::vector<double>> parse_double_list(const std::string& text, const std::string& flag,
                                                int count);

}  // namespace modalfold::cli
