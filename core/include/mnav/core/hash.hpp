// SHA-256 (FIPS 180-4) of bytes and of files: what provenance records for
// scenario, plugin and weights files, and what a plugin manifest records of
// its module. The hex digests are those of `sha256sum`.
#pragma once

#include <string>
#include <string_view>

#include "mnav/core/export.hpp"

namespace mnav {

/// Lower-case hex SHA-256 of `bytes`.
MNAV_CORE_API std::string sha256_hex(std::string_view bytes);

/// Lower-case hex SHA-256 of the file's contents; mnav::Error naming the
/// file when it cannot be read.
MNAV_CORE_API std::string sha256_file(const std::string& path);

}  // namespace mnav
