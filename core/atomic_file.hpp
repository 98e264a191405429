#pragma once
//! Atomic output: content goes to a temporary file in the target's folder, then is renamed
//! over the final name, so an interrupted run never leaves a half-written file behind.

#include <filesystem>
#include <functional>
#include <string_view>

namespace skelseg {

//! Calls `write(tmp_path)` to produce the file at a temporary path beside `path` (same
//! extension, so format-sniffing writers work), then renames it to `path`. Creates missing
//! parent folders. On any failure the temporary file is removed and a FileError thrown.
void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path& tmp)>& write);

//! Writes `text` to `path` atomically.
void write_text_atomically(const std::filesystem::path& path, std::string_view text);

}  // namespace skelseg
