#include "mnav/core/error.hpp"

namespace mnav {

std::string one_line(const std::string& text) {
  std::string s;
  s.reserve(text.size());
  for (std::size_t k = 0; k < text.size(); ++k) {
    const auto c = static_cast<unsigned char>(text[k]);
    const auto next = [&](std::size_t j) { return k + j < text.size() ? static_cast<unsigned char>(text[k + j]) : 0; };
    if (c == '\n' || c == '\r') {
      s += ' ';
    } else if (c == 0xC2 && next(1) == 0x85) {  // U+0085 NEXT LINE
      s += ' ';
      k += 1;
    } else if (c == 0xE2 && next(1) == 0x80 && (next(2) == 0xA8 || next(2) == 0xA9)) {  // U+2028, U+2029
      s += ' ';
      k += 2;
    } else if (c < 0x20 || c == 0x7F) {
      static const char* hex = "0123456789abcdef";
      s += "\\x";
      s += hex[c >> 4];
      s += hex[c & 15];
    } else {
      s += static_cast<char>(c);
    }
  }
  return s;
}

namespace {
std::string compose(const std::string& file, const std::string& field, const std::string& msg) {
  std::string s;
  if (!file.empty()) s += file + ": ";
  if (!field.empty()) s += field + ": ";
  s += msg;
  return one_line(s);  // one line, always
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
