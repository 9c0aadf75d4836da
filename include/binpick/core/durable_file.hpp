#pragma once
// Writes that survive a crash or a power cut: the handoff log and the
// virtual cell's bin state. Each throws std::runtime_error naming the path
// and the system's reason.

#include <filesystem>
#include <string>

namespace binpick {

/// Throws std::runtime_error "<what> <path>: <the system's reason for errno>".
[[noreturn]] void fail_with_errno(const std::string& what, const std::filesystem::path& path);

/// Writes all of `data` to `fd` (retrying short writes and EINTR); `path` names it in errors.
void write_all(int fd, const std::string& data, const std::filesystem::path& path);

/// fsyncs a folder so that a rename or a new file in it is durable; best effort.
void fsync_directory(const std::filesystem::path& directory);

/// Replaces `path` whole or not at all: temporary file, fsync, rename, fsync of the folder.
void write_file_atomically(const std::filesystem::path& path, const std::string& data);

}  // namespace binpick
