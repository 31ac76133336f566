#include "server/convert.h"

#include <gtest/gtest.h>

#include <cstring>
#include <limits>

#include "server/stored_modes.h"

namespace modalfold::server {
namespace {

TEST(Convert, PacksLittleEndianDoublesAndFloats) {
  Eigen::VectorXd values(3);
  values << 1.0, -2.5, 1.0 / 3.0;
  const v1::ArrayChunk d = pack_array(values, v1::PRECISION_UNSPECIFIED);
  EXPECT_EQ(d.precision(), v1::PRECISION_DOUBLE);
  EXPECT_EQ(d.total(), 3);
  ASSERT_EQ(d.values().size(), 24u);
  // 1.0 = 0x3FF0000000000000: little-endian puts 0xF0 0x3F last.
  EXPECT_EQ(static_cast<unsigned char>(d.values()[6]), 0xF0);
  EXPECT_EQ(static_cast<unsigned char>(d.values()[7]), 0x3F);
  EXPECT_EQ(unpack_chunk(d), values);  // bit-exact

  const v1::ArrayChunk f = pack_array(values, v1::PRECISION_FLOAT);
  ASSERT_EQ(f.values().size(), 12u);
  const Eigen::VectorXd back = unpack_chunk(f);
  EXPECT_EQ(back[1], -2.5);
  EXPECT_EQ(back[2], static_cast<double>(static_cast<float>(1.0 / 3.0)));
}

TEST(Convert, ChunksCoverTheArray) {
  Eigen::VectorXd values = Eigen::VectorXd::LinSpaced(10, 0, 9);
  const v1::ArrayChunk first = pack_chunk(values, 0, 4, v1::PRECISION_DOUBLE);
  const v1::ArrayChunk last = pack_chunk(values, 8, 4, v1::PRECISION_DOUBLE);
  EXPECT_EQ(first.offset(), 0);
  EXPECT_EQ(first.values().size(), 32u);
  EXPECT_EQ(last.offset(), 8);
  EXPECT_EQ(last.total(), 10);
  EXPECT_EQ(last.values().size(), 16u);
  EXPECT_EQ(unpack_chunk(last)[1], 9.0);
}

LinearModes sample_modes() {
  LinearModes modes;
  modes.mass = MassModel::kNone;
  modes.eigenvalues = Eigen::VectorXd::LinSpaced(4, 0.0, 3.0);
  modes.vectors = Eigen::MatrixXd::Random(9, 4);
  modes.residuals = Eigen::VectorXd::Constant(4, 1e-13);
  modes.rigid_mode_count = 1;
  modes.degenerate_groups = {{1, 2}, {2, 3}};
  modes.shift = -0.125;
  modes.restarts = 7;
  modes.factorizations = 1;
  return modes;
}

TEST(Convert, ModesResultCutToCount) {
  const v1::ModesResult result = to_modes_result(sample_modes(), 3, true, 1.5);
  EXPECT_EQ(result.mass(), v1::MASS_MODEL_NONE);
  EXPECT_EQ(result.eigenvalues_size(), 3);
  EXPECT_EQ(result.residuals_size(), 3);
  EXPECT_EQ(result.rigid_mode_count(), 1);
  EXPECT_TRUE(result.cached());
  // {1, 2} survives; {2, 3} loses 3 and with it its degeneracy.
  ASSERT_EQ(result.degenerate_group_sizes_size(), 1);
  EXPECT_EQ(result.degenerate_group_sizes(0), 2);
  EXPECT_EQ(result.degenerate_group_members(1), 2);
}

TEST(Convert, StoredModesRoundTripBitExact) {
  const LinearModes modes = sample_modes();
  auto back = from_stored_modes(to_stored_modes(modes), 9);
  ASSERT_TRUE(back.ok()) << back.status().to_string();
  EXPECT_EQ(back->mass, modes.mass);
  EXPECT_EQ(std::memcmp(back->vectors.data(), modes.vectors.data(), sizeof(double) * 36), 0);
  EXPECT_EQ(back->eigenvalues, modes.eigenvalues);
  EXPECT_EQ(back->residuals, modes.residuals);
  EXPECT_EQ(back->degenerate_groups, modes.degenerate_groups);
  EXPECT_EQ(back->shift, modes.shift);
  EXPECT_EQ(back->restarts, 7);

  EXPECT_FALSE(from_stored_modes(to_stored_modes(modes), 12).ok());  // another sheet
  v1::StoredModes broken = to_stored_modes(modes);
  broken.mutable_vectors()->RemoveLast();
  EXPECT_EQ(from_stored_modes(broken, 9).status().code(), StatusCode::kInvalidArgument);
}

TEST(Convert, StoredDegenerateGroupsLargerThanTheMembersAreRefused) {
  // A corrupt file's group size near INT_MAX after a first group: the sum with the members
  // already taken must not overflow into "fits".
  v1::StoredModes stored = to_stored_modes(sample_modes());
  stored.clear_degenerate_group_sizes();
  stored.clear_degenerate_group_members();
  stored.add_degenerate_group_sizes(1);
  stored.add_degenerate_group_sizes(std::numeric_limits<int>::max());
  stored.add_degenerate_group_members(0);
  const auto loaded = from_stored_modes(stored, 9);
  EXPECT_EQ(loaded.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(loaded.status().message().find("degenerate groups"), std::string::npos);
}

TEST(Convert, StepKeepsEveryField) {
  StepRecord r;
  r.step = 2;
  r.coefficient = 0.5;
  r.energy.membrane = 1;
  r.energy.bending = 2;
  r.max_in_plane_strain = 1e-3;
  r.newton_iterations = 4;
  r.converged = true;
  r.stable = true;
  r.positions = Eigen::VectorXd::Ones(6);
  const v1::Step without = to_step(r, false, v1::PRECISION_DOUBLE);
  EXPECT_EQ(without.step(), 2);
  EXPECT_EQ(without.energy().total(), 3);
  EXPECT_TRUE(without.converged());
  EXPECT_FALSE(without.has_positions());
  const v1::Step with = to_step(r, true, v1::PRECISION_FLOAT);
  EXPECT_EQ(with.positions().total(), 6);
  EXPECT_EQ(with.positions().values().size(), 24u);
  EXPECT_EQ(with.lattice_vector_0_size(), 0);  // not periodic
  r.lattice_vectors =
      LatticeVectors{Eigen::Vector3d(0.098, 0.001, 0), Eigen::Vector3d(-0.002, 0.1, 0)};
  const v1::Step periodic = to_step(r, false, v1::PRECISION_DOUBLE);
  ASSERT_EQ(periodic.lattice_vector_0_size(), 3);
  ASSERT_EQ(periodic.lattice_vector_1_size(), 3);
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(periodic.lattice_vector_0(a), (*r.lattice_vectors)[0][a]);
    EXPECT_EQ(periodic.lattice_vector_1(a), (*r.lattice_vectors)[1][a]);
  }
}

TEST(Convert, DesignIterationKeepsEveryField) {
  DesignIterationInfo info;
  info.iteration = 3;
  info.objective = 0.25;
  info.gradient_norm = 0.5;
  info.coefficients = Eigen::Vector2d(0.1, -0.2);
  info.inside_fraction = 0.75;
  info.elapsed_seconds = 1.5;
  info.equilibrium_solves = 7;
  const v1::DesignIteration free = to_design_iteration(info);
  EXPECT_EQ(free.iteration(), 3);
  EXPECT_EQ(free.objective(), 0.25);
  EXPECT_EQ(free.gradient_norm(), 0.5);
  ASSERT_EQ(free.coefficients_size(), 2);
  EXPECT_EQ(free.coefficients(1), -0.2);
  EXPECT_EQ(free.inside_fraction(), 0.75);
  EXPECT_EQ(free.elapsed_seconds(), 1.5);
  EXPECT_EQ(free.equilibrium_solves(), 7);
  EXPECT_EQ(free.rigid_parameters_size(), 0);  // no rigid transform optimised
  info.rigid_parameters = Eigen::VectorXd::LinSpaced(6, 1.0, 6.0);
  const v1::DesignIteration rigid = to_design_iteration(info);
  ASSERT_EQ(rigid.rigid_parameters_size(), 6);
  for (int k = 0; k < 6; ++k) EXPECT_EQ(rigid.rigid_parameters(k), k + 1.0);
}

}  // namespace
}  // namespace modalfold::server
