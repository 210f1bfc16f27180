#include "mnav/core/error.hpp"

namespace mnav {

namespace {
std::string compose(const std::string& file, const std::string& field, const std::string& msg) {
  std::string s;
  if (!file.empty()) s += file + ": ";
  if (!field.empty()) s += field + ": ";
  s += msg;
  // One line, always.
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}
}  // namespace

Error::Error(std::string file, std::string field, std::string message)
    : std::runtime_error(compose(file, field, message)),
      file_(std::move(file)),
      field_(std::move(field)),
      message_(std::move(message)) {}

Error Error::in_file(const std::string& file) const {
  return file_.empty() ? Error(file, field_, message_) : *this;
}

}  // namespace mnav
