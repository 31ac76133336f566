#pragma once
/// Binary glTF 2.0 (.glb) export of a folding sequence, so any glTF viewer plays the fold:
/// one mesh on the rest shape with one morph target per frame and a weights animation.

#include <cstdint>
#include <string>
#include <vector>

#include "client/export/folding_sequence.h"
#include "core/common/status.h"

namespace modalfold {

/// Seconds between consecutive frames in the exported animation (keyframe k at k * this).
inline constexpr double kGlbSecondsPerFrame = 0.5;

/// Writes path as a .glb: POSITION (float32, rest positions, with accessor min/max), NORMAL
/// (area-weighted vertex normals), uint32 indices, a double-sided material; per frame one
/// morph target (POSITION and NORMAL displacements from the rest shape, named by
/// coefficient in mesh.extras.targetNames); one animation channel on the node's weights
/// with a LINEAR sampler whose keyframe k selects target k alone. The default weights show
/// frame 0. Chunks 4-byte aligned (JSON padded with spaces, BIN with zeros); same input
/// gives the same bytes. Errors: kInvalidArgument for an invalid or face-less sequence,
/// kInternal when the file cannot be written.
Status write_glb(const FoldingSequence& sequence, const std::string& path);

/// What inspect_glb read back from a .glb.
struct GlbSummary {
  uint32_t version = 0;                 ///< header version (2)
  uint32_t declared_length = 0;         ///< total length from the header [bytes]
  uint64_t file_length = 0;             ///< actual file size [bytes]
  std::vector<uint32_t> chunk_lengths;  ///< data length of each chunk (JSON first) [bytes]
  std::string generator;                ///< asset.generator
  int vertex_count = 0;                 ///< count of the first primitive's POSITION accessor
  int index_count = 0;                  ///< count of its indices accessor (3 per triangle)
  int morph_target_count = 0;           ///< its morph targets
  int animation_count = 0;
  int keyframe_count = 0;  ///< input count of the first animation's first sampler
};

/// Parses a .glb's header, chunks and JSON and checks its structure: magic, version 2,
/// declared length equal to the file size, 4-byte chunk lengths, JSON then BIN chunk, every
/// accessor inside its buffer view and every view inside the BIN chunk, POSITION min/max
/// present. Errors: kNotFound for a missing file, kInvalidArgument naming the violation.
StatusOr<GlbSummary> inspect_glb(const std::string& path);
/// inspect_glb of a .glb's bytes (errors without the path).
StatusOr<GlbSummary> inspect_glb_bytes(const std::vector<uint8_t>& bytes);

}  // namespace modalfold
