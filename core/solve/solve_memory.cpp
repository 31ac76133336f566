#include "core/solve/solve_memory.h"

#include <fmt/format.h>

#include <algorithm>
#include <string>

#include "core/common/byte_size.h"
#include "core/solve/sparse_cholesky.h"

namespace modalfold {

std::int64_t analysed_factor_bytes(const SparseCholesky& cholesky) {
  return cholesky.factor_values() * static_cast<std::int64_t>(sizeof(double)) +
         cholesky.factor_indices() * static_cast<std::int64_t>(sizeof(int));
}

Status check_solve_memory(std::int64_t factor_bytes, std::size_t extra_entries, std::int64_t limit,
                          const std::function<Status(std::int64_t)>& grant) {
  const std::int64_t entry_bytes =
      static_cast<std::int64_t>(extra_entries) * kExtraHessianEntryBytes;
  const std::int64_t needed = factor_bytes + entry_bytes;
  if ((limit <= 0 && !grant) || needed <= limit) return {};
  Status granted = grant ? grant(needed) : Status{};
  if (grant && granted.ok()) return {};
  const std::string figures = fmt::format(
      "the equilibrium solve with contact needs {} (its factor {}, contact's {} Hessian entries "
      "{}), {} more than the {} its memory reservation leaves for them",
      format_bytes(needed), format_bytes(factor_bytes), extra_entries, format_bytes(entry_bytes),
      format_bytes(needed - std::max<std::int64_t>(limit, 0)),
      format_bytes(std::max<std::int64_t>(limit, 0)));
  if (!grant) return {StatusCode::kResourceExhausted, figures};
  return {StatusCode::kResourceExhausted, figures + ", and " + granted.message()};
}

}  // namespace modalfold
