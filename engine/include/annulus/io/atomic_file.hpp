#pragma once
// Every file a reader may see while it is written (run caches, model artifacts, results picked up
// by another process) is written whole or not at all: to a temporary beside it, then renamed.
#include <filesystem>
#include <optional>
#include <string_view>

namespace annulus::io {

// Writes `text` to path.tmp.<pid>.<thread> and renames it onto `path` (atomic on one file
// system). `permissions`, when given, are set before the rename. Throws std::runtime_error
// naming the path when the file cannot be written.
void writeFileAtomically(const std::filesystem::path& path, std::string_view text,
                         std::optional<std::filesystem::perms> permissions = std::nullopt);

}  // namespace annulus::io
