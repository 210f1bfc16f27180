// Configuration and loading errors. Per-step outcomes are statuses, not
// exceptions; internal invariants are assertions.
#pragma once

#include <stdexcept>
#include <string>

#include "mnav/core/export.hpp"

namespace mnav {

/// Bad input: a file, a field in it, and what is wrong. what() is one line,
/// "FILE: FIELD: MESSAGE" (either of FILE and FIELD may be empty), which the
/// mnav tool prints before exiting with status 2.
class MNAV_CORE_API Error : public std::runtime_error {
 public:
  Error(std::string file, std::string field, std::string message);

  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }
  const std::string& message() const { return message_; }

  /// A copy naming `file` where this error named none.
  Error in_file(const std::string& file) const;

 private:
  std::string file_, field_, message_;
};

/// `text` made safe for one line of a terminal: line breaks (\n, \r, and
/// the Unicode ones U+0085, U+2028, U+2029 in UTF-8) become spaces, other
/// control bytes become \xNN escapes. What Error::what() and the mnav tool
/// print.
MNAV_CORE_API std::string one_line(const std::string& text);

}  // namespace mnav
