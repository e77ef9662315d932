#pragma once
/// Files written whole or not at all: data goes to a temporary name beside the target, is
/// flushed, and is renamed over it, so an interrupted run never leaves a torn file.

#include <filesystem>
#include <string>
#include <string_view>

namespace kinsim {

/// Writes `bytes` to `path` atomically. Throws RuntimeError naming the path on failure.
void WriteFileAtomic(const std::filesystem::path& path, std::string_view bytes);

/// Reads a whole file. Throws InputError naming the path when it cannot be read.
std::string ReadFile(const std::filesystem::path& path);

}  // namespace kinsim
