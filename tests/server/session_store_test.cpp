#include "server/session_store.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/model/sheet.h"
#include "server/durable_file.h"
#include "test_server.h"

namespace modalfold::server {
namespace {

std::unique_ptr<SessionStore> open_store(SessionStoreOptions options) {
  auto store = SessionStore::open(std::move(options));
  EXPECT_TRUE(store.ok()) << store.status().to_string();
  return std::move(store).value();
}

TEST(SessionStore, ContactDistanceMustSuitTheMesh) {
  auto store = open_store({});
  const std::pair<double, std::string> rows[] = {
      // Too thin: the barrier's stiffness overflowed (a crash in the predictor, at 1e-300 m).
      {1e-300,
       "contact.activation_distance: must be 0 (derived) or at least 1e-06 x the mean edge length"},
      {1e-9,
       "contact.activation_distance: must be 0 (derived) or at least 1e-06 x the mean edge length"},
      // Too thick: neighbouring elements would sit in the barrier at rest.
      {10.0, "contact.activation_distance: must be below 0.5 x the mean edge length"},
  };
  for (const auto& [distance, prefix] : rows) {
    v1::Scene scene = testing::small_scene(4);
    scene.mutable_contact()->set_activation_distance(distance);
    const auto created = store->create(scene);
    ASSERT_EQ(created.status().code(), StatusCode::kInvalidArgument) << distance;
    EXPECT_EQ(created.status().message().rfind(prefix, 0), 0u) << created.status().message();
  }
  v1::Scene fine = testing::small_scene(4);
  fine.mutable_contact()->set_activation_distance(1e-3);
  EXPECT_TRUE(store->create(fine).ok());
  // Below half an edge, but above the clearance at rest of a mesh of slivers (2 x 200 cells
  // of 100 x 1 mm on 0.2 m: rows 1 mm apart, edges 34 mm on average).
  v1::Scene slivers = testing::small_scene(4);
  slivers.mutable_mesh()->mutable_rectangle()->set_nx(2);
  slivers.mutable_mesh()->mutable_rectangle()->set_ny(200);
  slivers.mutable_mesh()->mutable_rectangle()->set_width(0.2);
  slivers.mutable_mesh()->mutable_rectangle()->set_height(0.2);
  slivers.mutable_contact()->set_mode(v1::CONTACT_MODE_AUTO);
  slivers.mutable_contact()->set_activation_distance(3e-3);
  const auto inside = store->create(slivers);
  ASSERT_EQ(inside.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(inside.status().message().find("above the sheet's clearance at rest"),
            std::string::npos)
      << inside.status().message();
  slivers.mutable_contact()->set_activation_distance(2e-4);
  EXPECT_TRUE(store->create(slivers).ok());
  slivers.mutable_contact()->set_mode(v1::CONTACT_MODE_OFF);  // no contact: nothing sits in it
  slivers.mutable_contact()->set_activation_distance(3e-3);
  EXPECT_TRUE(store->create(slivers).ok());
}

TEST(SessionStore, CreateGetListRemove) {
  auto store = open_store({});
  auto created = store->create(testing::small_scene(4));
  ASSERT_TRUE(created.ok()) << created.status().to_string();
  const v1::Session session = (*created)->snapshot();
  EXPECT_EQ(session.id().size(), 32u);
  EXPECT_EQ(session.routing_key(), session.id());
  EXPECT_EQ(session.summary().vertex_count(), 25);
  EXPECT_EQ(session.summary().face_count(), 32);
  EXPECT_EQ(session.summary().dof_count(), 75);
  EXPECT_EQ(session.summary().hinge_count(), 40);
  EXPECT_EQ(session.summary().component_count(), 1);
  EXPECT_EQ(session.summary().bounding_box_min(0), -0.1);
  EXPECT_EQ(session.summary().bounding_box_max(1), 0.1);
  EXPECT_GT(session.created_unix_ms(), 0);

  EXPECT_TRUE(store->get(session.id()).ok());
  EXPECT_EQ(store->get("nope").status().code(), StatusCode::kNotFound);

  for (int i = 0; i < 4; ++i) ASSERT_TRUE(store->create(testing::small_scene(2)).ok());
  std::string next;
  auto page = store->list(2, "", &next);
  ASSERT_EQ(page.size(), 2u);
  EXPECT_LT(page[0].id(), page[1].id());
  EXPECT_EQ(next, page[1].id());
  int total = 2;
  while (!next.empty()) total += static_cast<int>(store->list(2, next, &next).size());
  EXPECT_EQ(total, 5);

  EXPECT_TRUE(store->remove(session.id()).ok());
  EXPECT_EQ(store->remove(session.id()).code(), StatusCode::kNotFound);
  EXPECT_EQ(store->size(), 4);
}

TEST(SessionStore, Limits) {
  SessionStoreOptions options;
  options.max_sessions = 2;
  options.max_vertices = 30;
  auto store = open_store(options);
  ASSERT_TRUE(store->create(testing::small_scene(4)).ok());
  auto too_big = store->create(testing::small_scene(6));
  EXPECT_EQ(too_big.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(too_big.status().message(), "mesh.rectangle: 49 vertices exceed the limit of 30");
  ASSERT_TRUE(store->create(testing::small_scene(4)).ok());
  auto full = store->create(testing::small_scene(4));
  EXPECT_EQ(full.status().code(), StatusCode::kResourceExhausted);
  EXPECT_NE(full.status().message().find("session limit reached (2 sessions)"), std::string::npos);
}

TEST(SessionStore, RefusesMeshPathsUnlessAllowed) {
  v1::Scene scene;
  scene.mutable_mesh()->set_path(std::string(MODALFOLD_EXAMPLES_DIR) + "/meshes/square20x20.obj");
  auto refused = open_store({})->create(scene);
  EXPECT_EQ(refused.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(refused.status().message().rfind("mesh.path: ", 0), 0u);
  SessionStoreOptions options;
  options.allow_mesh_paths = true;
  auto allowed = open_store(options)->create(scene);
  ASSERT_TRUE(allowed.ok()) << allowed.status().to_string();
  EXPECT_EQ((*allowed)->snapshot().summary().vertex_count(), 441);
}

TEST(SessionStore, IdleSessionsExpire) {
  // The store's clock is stepped by hand: lifetimes are exact, and no test time is slept.
  auto now =
      std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
  SessionStoreOptions options;
  options.ttl = std::chrono::minutes(10);
  options.clock = [now] { return *now; };
  auto store = open_store(options);
  auto idle = store->create(testing::small_scene(2));
  auto busy = store->create(testing::small_scene(2));
  auto used = store->create(testing::small_scene(2));
  ASSERT_TRUE(idle.ok() && busy.ok() && used.ok());
  const std::string idle_id = (*idle)->id(), busy_id = (*busy)->id(), used_id = (*used)->id();
  std::unique_lock computing((*busy)->computation_mutex());  // a computation in progress
  for (int i = 0; i < 5; ++i) {
    *now += std::chrono::minutes(3);
    ASSERT_TRUE(store->get(used_id).ok()) << i;  // keeps it alive
  }
  EXPECT_EQ(store->get(idle_id).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(store->evict_expired(), 0);  // busy is locked, used was just touched
  computing.unlock();
  EXPECT_EQ(store->evict_expired(), 1);  // busy, idle since it was made, once it is free
  EXPECT_EQ(store->get(busy_id).status().code(), StatusCode::kNotFound);
  *now += options.ttl;  // used, idle for exactly the lifetime: not longer than it
  EXPECT_EQ(store->evict_expired(), 0);
  *now += std::chrono::milliseconds(1);
  EXPECT_EQ(store->evict_expired(), 1);
  EXPECT_EQ(store->get(used_id).status().code(), StatusCode::kNotFound);
}

TEST(SessionStore, PersistsAndReloadsMovingCorruptFilesAside) {
  testing::TempDir dir;
  SessionStoreOptions options;
  options.data_dir = dir.str();
  std::string id;
  Eigen::VectorXd reference;
  {
    auto store = open_store(options);
    auto created = store->create(testing::small_scene(3));
    ASSERT_TRUE(created.ok());
    id = (*created)->id();
    reference = (*created)->sheet()->reference_positions();
    LinearModes modes;
    modes.mass = MassModel::kLumped;
    modes.eigenvalues = Eigen::VectorXd::LinSpaced(2, 0.0, 1.0);
    modes.vectors = Eigen::MatrixXd::Random(48, 2);
    modes.residuals = Eigen::VectorXd::Zero(2);
    ASSERT_TRUE(store->store_modes(**created, std::make_shared<const LinearModes>(modes)).ok());
  }
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "sessions" / (id + ".pb")));
  std::ofstream(dir.path() / "sessions" / "00000000000000000000000000000000.pb") << "not a proto";
  std::ofstream(dir.path() / "sessions" / "x.pb.tmp-1234") << "half written";

  auto store = open_store(options);
  EXPECT_EQ(store->size(), 1);
  auto loaded = store->get(id);
  ASSERT_TRUE(loaded.ok());
  EXPECT_EQ((*loaded)->sheet()->reference_positions(), reference);
  EXPECT_EQ((*loaded)->snapshot().cached_modes().at("lumped"), 2);
  EXPECT_EQ((*loaded)->modes(MassModel::kLumped)->vectors.cols(), 2);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "sessions" / "x.pb.tmp-1234"));
  // The unreadable file is kept for inspection, out of the way of the next start.
  EXPECT_FALSE(
      std::filesystem::exists(dir.path() / "sessions" / "00000000000000000000000000000000.pb"));
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "sessions" /
                                      "00000000000000000000000000000000.pb.corrupt"));

  ASSERT_TRUE(store->remove(id).ok());
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "sessions" / (id + ".pb")));
}

// The fuzz seed session_file/regression_other_tenant.bin: a stored file whose tenant is not
// the default one (one bit from "default") loads as that tenant's session, answered to it
// alone, after a restart as before.
TEST(SessionStore, ReloadedSessionsKeepTheirTenant) {
  testing::TempDir dir;
  SessionStoreOptions options;
  options.data_dir = dir.str();
  const std::string tenant = "ddfault";
  std::string id;
  {
    auto store = open_store(options);
    auto created = store->create(testing::small_scene(3), {}, tenant);
    ASSERT_TRUE(created.ok());
    id = (*created)->id();
  }
  auto store = open_store(options);
  EXPECT_EQ(store->size(), 1);
  EXPECT_EQ(store->get(id).status().code(), StatusCode::kNotFound);
  auto loaded = store->get(id, tenant);
  ASSERT_TRUE(loaded.ok()) << loaded.status().to_string();
  EXPECT_EQ((*loaded)->tenant(), tenant);
  std::string next;
  EXPECT_TRUE(store->list(10, "", &next).empty());
  EXPECT_EQ(store->list(10, "", &next, tenant).size(), 1u);
}

}  // namespace
}  // namespace modalfold::server
