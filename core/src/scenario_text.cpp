// check_yaml_text: the checks made on a scenario's text before yaml-cpp
// reads it (docs/scenario-format.md): printable UTF-8, commas where yaml-cpp
// 0.7 would loop on them, long flow lines, a quoted scalar the file ends in.
#include <cstdio>
#include <string>

#include "mnav/core/error.hpp"
#include "mnav/core/scenario.hpp"

namespace mnav {

void check_yaml_text(const std::string& y, const std::string& source) {
  constexpr std::size_t kMaxFlowItemsPerLine = 20000;
  // A small scanner: quoted scalars (which may span lines), comments, flow
  // depth, block scalars (| and >: their more-indented lines are text), and
  // whether the scanner stands where a token may begin (line start, after
  // "- ", "? ", ": ", after a flow indicator).
  int depth = 0;
  char quote = 0;
  bool quote_at_token = false;  // the open quote began where a token may (not inside a flow scalar)
  // A plain scalar may go on over the next, more indented lines (in flow
  // context over any line): a quote that begins such a line is text, not
  // the start of a quoted scalar.
  bool carry = false;
  std::size_t carry_indent = 0;
  std::size_t line = 1, block_indent = std::string::npos;
  std::size_t k = 0;
  const std::size_t n = y.size();
  auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  // YAML is printable text: no control bytes but tab, LF and CR (a NUL
  // made yaml-cpp stop reading and loop).
  // And UTF-8 (YAML's encoding here, and the JSON outputs'): no stray
  // continuation byte, no overlong form, no surrogate, nothing past U+10FFFF.
  for (std::size_t j = 0, l = 1; j < n; ++j) {
    const auto c = static_cast<unsigned char>(y[j]);
    if (c == '\n') ++l;
    else if ((c < 0x20 && c != '\t' && c != '\r') || c == 0x7F)
      throw Error(source, "", "YAML syntax error at line " + std::to_string(l) + ": control character " +
                                  one_line(std::string(1, static_cast<char>(c))) + " (YAML is printable text)");
    if (c < 0x80) continue;
    std::size_t more = 0;
    unsigned char lo = 0x80, hi = 0xBF;  // the second byte's range
    if (c >= 0xC2 && c <= 0xDF) more = 1;
    else if (c >= 0xE0 && c <= 0xEF) more = 2, lo = c == 0xE0 ? 0xA0 : 0x80, hi = c == 0xED ? 0x9F : 0xBF;
    else if (c >= 0xF0 && c <= 0xF4) more = 3, lo = c == 0xF0 ? 0x90 : 0x80, hi = c == 0xF4 ? 0x8F : 0xBF;
    bool ok = more > 0 && j + more < n;
    for (std::size_t m = 1; ok && m <= more; ++m) {
      const auto b = static_cast<unsigned char>(y[j + m]);
      ok = m == 1 ? (b >= lo && b <= hi) : (b >= 0x80 && b <= 0xBF);
    }
    if (!ok) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%02X", static_cast<unsigned>(c));
      throw Error(source, "", "not UTF-8 text: an invalid byte sequence at line " + std::to_string(l) +
                                  " (starting with byte " + hex + ")");
    }
    j += more;
  }
  while (k < n) {
    const std::size_t start = k;
    while (k < n && y[k] == ' ') ++k;
    const std::size_t indent = k - start;
    const bool blank = k == n || y[k] == '\n' || (y[k] == '\r' && (k + 1 == n || y[k + 1] == '\n'));
    if (block_indent != std::string::npos) {
      if (!blank && indent <= block_indent) {
        block_indent = std::string::npos;
      } else {
        while (k < n && y[k] != '\n') ++k;
        ++k, ++line;
        continue;
      }
    }
    const bool continues = quote == 0 && carry && (depth > 0 || indent > carry_indent);
    bool comment = false;
    bool token = quote == 0;  // may a token begin here?
    bool plain = false;       // inside a plain scalar (where ',' is text in block context)
    bool scalar_done = false; // a quoted scalar ended here: no plain scalar until the next token
    char ind = 0;             // an indicator ('-', '?', ':') if whitespace follows
    // Flow items on this line: yaml-cpp keeps every token of a line in
    // memory while the line might still turn out to be a key (about 300
    // bytes each), so a long one-line collection is refused here; written
    // over several lines, it is parsed as it is read.
    std::size_t items = 0;
    if (token && indent == 0 && k + 3 <= n && (y.compare(k, 3, "---") == 0 || y.compare(k, 3, "...") == 0) &&
        (k + 3 == n || space(y[k + 3]) || y[k + 3] == '\n'))
      k += 3;  // a document marker: a token may follow
    for (; k < n && y[k] != '\n'; ++k) {
      const char c = y[k];
      if (quote) {
        if (quote == '\'' && c == '\'') {
          if (k + 1 < n && y[k + 1] == '\'') ++k;
          else quote = 0;
        } else if (quote == '"' && c == '\\') {
          ++k;
        } else if (quote == '"' && c == '"') {
          quote = 0;
        }
        if (!quote) scalar_done = true, plain = false;
        continue;
      }
      if (space(c)) {
        if (ind) token = true, plain = false, scalar_done = false;
        ind = 0;
        continue;
      }
      if (c == '#' && (k == start + indent || space(y[k - 1]))) {
        comment = true;
        while (k + 1 < n && y[k + 1] != '\n') ++k;
        continue;
      }
      if ((c == '!' || c == '&') && token) {
        // A node property (tag or anchor): the node itself still begins after it.
        while (k + 1 < n && !space(y[k + 1]) && y[k + 1] != '\n' && y[k + 1] != ',' && y[k + 1] != '[' &&
               y[k + 1] != ']' && y[k + 1] != '{' && y[k + 1] != '}')
          ++k;
        continue;
      }
      const bool was_token = token;
      token = false;
      ind = 0;
      // In block context a ',' is text inside a plain scalar and nothing
      // anywhere else (yaml-cpp loops on it: after a quoted scalar, a flow
      // collection, a property, at a token start).
      if (c == ',' && depth == 0 && !plain)
        throw Error(source, "", "YAML syntax error at line " + std::to_string(line) +
                                    ": ',' outside a flow collection ([...] or {...})");
      if ((c == '\'' || c == '"') && (was_token || depth > 0)) {
        quote = c;
        quote_at_token = was_token && !(continues && k == start + indent);
      } else if ((c == '[' || c == '{') && (was_token || depth > 0)) {
        ++depth;
        token = true;
        ++items;
      } else if ((c == ']' || c == '}') && depth > 0) {
        --depth;
        token = true;
      } else if (c == ',' && depth > 0) {
        token = true;
        if (++items > kMaxFlowItemsPerLine)
          throw Error(source, "", "line " + std::to_string(line) + " holds more than " +
                                      std::to_string(kMaxFlowItemsPerLine) +
                                      " flow items ([...] or {...} entries); write long sequences over several lines");
      } else if (c == ':' || ((c == '-' || c == '?') && was_token)) {
        ind = c;
        if (c == ':' && depth > 0) token = true;
      } else if ((c == '|' || c == '>') && depth == 0 && was_token) {
        block_indent = indent;  // the more-indented lines that follow are the scalar's text
      }
      // A plain scalar begins at a token start with any other character and
      // goes on up to ": " (handled by ind above) or the line's end.
      if (depth == 0 && !quote && !scalar_done && c != ']' && c != '}' && c != '[' && c != '{' && c != '|' && c != '>' &&
          !((c == '-' || c == '?') && was_token) && c != ':')
        plain = true;
    }
    if (!blank) {
      if (!continues) carry_indent = indent;  // the line the scalar began on
      carry = quote == 0 && !comment && (depth > 0 ? !token && !scalar_done : plain);
    }
    ++k, ++line;
  }
  if (quote && quote_at_token)
    throw Error(source, "", std::string("YAML syntax error: the file ends inside a quoted scalar (") + quote +
                                " without its closing " + quote + ")");
}

}  // namespace mnav
