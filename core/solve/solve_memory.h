#pragma once
/// What a static solve holds that only its states decide, held against its memory limit
/// (NewtonOptions::memory_limit_bytes) at runtime, because no estimate made before the solve
/// can know it: the factor of a contact-merged Hessian, whose fill grows where contact
/// couples distant parts of the sheet, and the contact term's Hessian entries, which grow
/// with the area in contact (docs/contact.md, "Memory of a fold with contact"). Beyond the
/// limit a grant may allow more (the server grows the computation's reservation). Checked only
/// while an extra term is active or changes the pattern: a solve without contact costs
/// nothing here.

#include <cstddef>
#include <cstdint>
#include <functional>

#include "core/common/status.h"

namespace modalfold {

class SparseCholesky;

/// What one Hessian entry of an extra term costs a solve, from the containers that hold it:
/// the triplet (16 B) in a list grown by half its size (24 B); the merge's packed sequence
/// (8 B), contribution (16 B), and its build's reduced row, column and column order (12 B);
/// its share of the merged matrix's contact entries (at most a value and an index, 12 B: the
/// stencils' blocks are emitted as their upper triangles, extra_potential.h, so no two
/// triplets of one block share a slot); and, while the list grows, its old buffer beside the
/// new one (16 B): 88 B. Measured by `contact_bench --flat-fold N` (a sheet folded flat onto
/// itself, 75 entries per constraint): at 80×80 the peak RSS grew 300 MB with contact for
/// 4.42M entries, of which 40 MB is the factor's added fill: 59 B per entry, below this.
inline constexpr std::int64_t kExtraHessianEntryBytes = 88;

/// The bytes the numeric factor of the analysed pattern will hold (its values and row
/// indices, from the symbolic analysis); 0 before an analysis.
std::int64_t analysed_factor_bytes(const SparseCholesky& cholesky);

/// OK when the factor and `extra_entries` Hessian entries fit `limit` bytes (0 = no limit,
/// unless `grant` is set), or, over it, when `grant` (NewtonOptions::memory_grant) allows all
/// they need; otherwise kResourceExhausted naming the figures, the limit and why the grant
/// was refused.
Status check_solve_memory(std::int64_t factor_bytes, std::size_t extra_entries, std::int64_t limit,
                          const std::function<Status(std::int64_t)>& grant = {});

}  // namespace modalfold
