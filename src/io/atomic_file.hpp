#pragma once
// Whole-file writes that a reader (or a restart after a crash) never sees half done.
#include <filesystem>
#include <string>
#include <string_view>

namespace granseg {

// Replaces `target` with `content`: writes a temporary file in the same directory,
// fsyncs it, renames it over the target and fsyncs the directory, so the target is
// either the old complete file or the new one. On failure the temporary is removed
// and OutputError says which file and why (strerror).
void write_file_atomic(const std::filesystem::path& target, std::string_view content);

// The whole content of a file; InputError naming the file if it cannot be read.
std::string read_file(const std::filesystem::path& file);

}  // namespace granseg
