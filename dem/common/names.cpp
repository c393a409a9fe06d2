#include "dem/common/names.hpp"

#include <cstdio>

namespace common {

namespace {
bool name_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
         c == '-';
}
}  // namespace

std::string suggest_name(std::string_view s) {
  std::string o;
  for (char c : s) o += name_char(c) ? c : '_';
  for (std::size_t k; (k = o.find("..")) != std::string::npos;) o.replace(k, 2, "_");
  if (o.size() > kMaxNameLength) o.resize(kMaxNameLength);
  return o;
}

std::string name_problem(std::string_view s) {
  if (s.empty()) return "must not be empty (it names a folder or a file)";
  std::string why;
  if (s.size() > kMaxNameLength) {
    why = "is " + std::to_string(s.size()) + " characters long; at most " + std::to_string(kMaxNameLength) +
          " are allowed";
  } else if (s.find("..") != std::string::npos) {
    why = "must not contain \"..\" (a name must not lead out of the output folder)";
  } else {
    for (char c : s)
      if (!name_char(c)) {
        const auto u = static_cast<unsigned char>(c);
        char b[16];
        if (u < 0x20 || u >= 0x7f)
          std::snprintf(b, sizeof b, "\\x%02X", u);
        else
          std::snprintf(b, sizeof b, "'%c'", c);
        why = std::string("contains ") + b + "; a name may hold only letters, digits, '.', '_' and '-'";
        break;
      }
  }
  if (why.empty()) return "";
  const std::string fix = suggest_name(s);
  if (!fix.empty() && fix != "." && fix != "_") why += "; e.g. \"" + fix + "\"";
  return why;
}

namespace {
// Length of the valid UTF-8 sequence of a printable character starting at s[k]; 0 if none.
std::size_t char_length(std::string_view s, std::size_t k) {
  const auto u = static_cast<unsigned char>(s[k]);
  if (u >= 0x20 && u < 0x7f) return 1;
  if (u < 0xc2 || u > 0xf4) return 0;
  const std::size_t len = u < 0xe0 ? 2 : u < 0xf0 ? 3 : 4;
  if (k + len > s.size()) return 0;
  for (std::size_t j = 1; j < len; ++j)
    if ((static_cast<unsigned char>(s[k + j]) & 0xc0) != 0x80) return 0;
  return len;
}
}  // namespace

bool is_text(std::string_view s) {
  for (std::size_t k = 0; k < s.size();) {
    if (s[k] == '\n' || s[k] == '\t' || s[k] == '\r') {
      ++k;
      continue;
    }
    const std::size_t len = char_length(s, k);
    if (len == 0) return false;
    k += len;
  }
  return true;
}

std::string printable(std::string_view s, std::size_t max_chars) {
  std::string o;
  std::size_t k = 0, n = 0;
  while (k < s.size()) {
    if (n >= max_chars) {
      o += "...";
      break;
    }
    const std::size_t len = char_length(s, k);
    if (len == 0) {
      char b[8];
      std::snprintf(b, sizeof b, "\\x%02X", static_cast<unsigned char>(s[k]));
      o += b;
      ++k;
    } else {
      o.append(s.substr(k, len));
      k += len;
    }
    ++n;
  }
  return o;
}

}  // namespace common
