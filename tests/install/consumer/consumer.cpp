// A user's program on the installed client library: connects to a modalfoldd, creates a
// session from a scene in proto3 JSON, computes its lowest modes and checks the answer a free
// sheet must give. Exit 0 when it holds, 1 (with the reason on stderr) when not, 2 on usage.
#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "client/client.h"

namespace {

constexpr char kSceneJson[] = R"({
  "name": "installed consumer",
  "mesh": {"rectangle": {"width": 0.2, "height": 0.2, "nx": 6, "ny": 6, "pattern": "alternating"}},
  "material": {"isotropic": {"youngs_modulus": 4e6, "poisson_ratio": 0.2, "thickness": 0.001,
                             "density": 500}}
})";
constexpr int kModeCount = 8;
constexpr int kRigidModes = 6;         // a free sheet: three translations, three rotations
constexpr double kMaxResidual = 1e-6;  // relative ||K u - lambda M u|| of an elastic mode

int fail(const std::string& why) {
  std::fprintf(stderr, "consumer: %s\n", why.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: consumer HOST:PORT\n");
    return 2;
  }
  modalfold::RemoteOptions options;
  options.address = argv[1];
  modalfold::StatusOr<modalfold::Client> client = modalfold::Client::connect_remote(options);
  if (!client.ok()) return fail(client.status().to_string());

  modalfold::StatusOr<modalfold::HealthStatus> health = client->health();
  if (!health.ok()) return fail("health: " + health.status().to_string());
  if (*health != modalfold::HealthStatus::kServing) {
    return fail(std::string("health: ") + modalfold::health_status_name(*health));
  }

  modalfold::v1::Scene scene;
  if (!google::protobuf::util::JsonStringToMessage(kSceneJson, &scene).ok()) {
    return fail("the scene JSON does not parse");
  }
  modalfold::StatusOr<modalfold::v1::Session> session = client->create_session(scene);
  if (!session.ok()) return fail("CreateSession: " + session.status().to_string());

  modalfold::StatusOr<modalfold::ModesResult> modes =
      client->compute_modes(session->id(), kModeCount, modalfold::v1::MASS_MODEL_LUMPED);
  if (!modes.ok()) return fail("ComputeModes: " + modes.status().to_string());
  const std::vector<double>& eigenvalues = modes->eigenvalues;
  std::printf("session %s: %d vertices; eigenvalues [s^-2]:", session->id().c_str(),
              session->summary().vertex_count());
  for (double value : eigenvalues) std::printf(" %.6g", value);
  std::printf("\n");

  if (static_cast<int>(eigenvalues.size()) != kModeCount) return fail("wrong number of modes");
  if (modes->residuals.size() != eigenvalues.size()) return fail("one residual per mode expected");
  if (modes->rigid_mode_count != kRigidModes) return fail("a free sheet has 6 rigid modes");
  if (!std::is_sorted(eigenvalues.begin(), eigenvalues.end())) return fail("not ascending");
  if (!(eigenvalues[kRigidModes] > 0.0)) return fail("the first elastic eigenvalue is not > 0");
  for (int i = kRigidModes; i < kModeCount; ++i) {
    if (!(modes->residuals[i] < kMaxResidual)) return fail("residual of mode " + std::to_string(i));
  }
  if (!client->delete_session(session->id()).ok()) return fail("DeleteSession");
  return 0;
}
