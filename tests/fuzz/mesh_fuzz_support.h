#pragma once
/// The mesh readers' fuzz property: whatever the reader accepts, validation handles without
/// crashing, and writing it back and reading that gives the same mesh (mesh_io.h promises
/// the same bits).

#include <cmath>
#include <cstring>
#include <functional>
#include <string>

#include "core/mesh/mesh_io.h"
#include "core/mesh/mesh_validation.h"
#include "tests/fuzz/fuzz_support.h"

namespace modalfold::fuzz {

/// Same faces, and the same coordinates bit for bit (any NaN equal to any NaN: the text
/// formats do not keep a NaN's payload).
inline bool same_mesh(const TriangleMesh& a, const TriangleMesh& b) {
  if (a.vertices.rows() != b.vertices.rows() || a.faces != b.faces) return false;
  for (Eigen::Index i = 0; i < a.vertices.size(); ++i) {
    const double x = a.vertices.data()[i];
    const double y = b.vertices.data()[i];
    if (std::isnan(x) && std::isnan(y)) continue;
    if (std::memcmp(&x, &y, sizeof x) != 0) return false;
  }
  return true;
}

/// `read` is the reader under test, `write_then_read` the round trips to check.
inline void check_mesh_reader(
    StatusOr<TriangleMesh> read,
    const std::vector<std::function<StatusOr<TriangleMesh>(const TriangleMesh&)>>& round_trips) {
  if (!read.ok()) {
    require(!read.status().message().empty(), "a refusal names what is wrong");
    return;
  }
  for (const auto& round_trip : round_trips) {
    StatusOr<TriangleMesh> again = round_trip(*read);
    require(again.ok(), "a mesh written back reads again");
    require(same_mesh(*read, *again), "a mesh written back reads as the same mesh");
  }
  (void)validate_mesh(*read);
}

}  // namespace modalfold::fuzz
