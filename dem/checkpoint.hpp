// Checkpoints of the complete world state: particles (in slot order), contact histories, the Verlet
// lists themselves, walls, model, time and step. Restoring the lists, not rebuilding them, is what
// makes "N steps, save, load, M steps" bitwise identical to N+M steps.
//
// File layout: magic "RSHRCKPT", u32 format version, u64 payload size, payload, u64 FNV-1a checksum of
// the payload. Written to a temporary file in the same directory, fsync'ed, then renamed over the
// target: a reader never sees a half-written checkpoint.
#pragma once

#include <string>

#include "dem/world.hpp"

namespace dem {

inline constexpr std::uint32_t kCheckpointVersion = 3;  // 2: periodic sector, image shifts; 3: column slots

// `user` is an opaque blob stored with the world (clients keep their own state there, e.g. a servo).
// Throws DemError when the file cannot be written (the old file, if any, is then left as it was).
void save_checkpoint(const std::string& path, const World& w, const std::string& user = {});
// The bytes save_checkpoint writes (for a caller that writes them itself, e.g. in the background).
std::string checkpoint_bytes(const World& w, const std::string& user = {});
// Throws DemError on a missing file, wrong magic or version, truncation or checksum mismatch.
World load_checkpoint(const std::string& path, std::string* user = nullptr);

}  // namespace dem
