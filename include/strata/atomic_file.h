// Files written whole or not at all: every file strata writes (images,
// tables, CSVs) goes to a temporary beside its target and is renamed over it
// once complete, so a reader never sees half a file and a failure leaves what
// was there before.
#pragma once

#include <functional>
#include <string>
#include <string_view>

namespace strata {

/// Writes `path` through `write(tmp)`, which fills the temporary file `tmp`
/// (in the same folder), then renames it over `path`. Whatever `write`
/// throws propagates, with the temporary removed. Throws std::runtime_error
/// naming `path` when its folder does not exist or the rename fails.
void write_atomically(const std::string& path, const std::function<void(const std::string& tmp)>& write);

/// The same for bytes already in memory (std::runtime_error naming `path`
/// when they cannot be written).
void write_file_atomically(const std::string& path, std::string_view bytes);

}  // namespace strata
