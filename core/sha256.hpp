#pragma once
// SHA-256 digests (OpenSSL) for stage stamps and the report's figure manifest.
#include <filesystem>
#include <string>
#include <string_view>

namespace sfs {

/// Lower-case hex SHA-256 of a byte string.
[[nodiscard]] std::string sha256_hex(std::string_view bytes);
/// Lower-case hex SHA-256 of a file's contents; throws RuntimeError naming the file.
[[nodiscard]] std::string sha256_file(const std::filesystem::path& path);

}  // namespace sfs
