// Names are data, never code or paths. Every name that becomes a directory or file name (study, case,
// calibration and scene names, case ids) or a string of a plot script is checked here: letters, digits,
// '.', '_' and '-' only, not empty, no "..", at most kMaxNameLength characters. The same rule
// everywhere, so that a name accepted by one command is accepted by all of them.
#pragma once

#include <string>
#include <string_view>

namespace common {

inline constexpr std::size_t kMaxNameLength = 100;

// "" when `s` is a valid name, otherwise the reason with a suggestion (a valid name built from it).
std::string name_problem(std::string_view s);

// `s` with every character outside [A-Za-z0-9._-] replaced by '_' and ".." collapsed; "" stays "".
std::string suggest_name(std::string_view s);

// `s` safe to print on a terminal or in a log line: control characters (newlines too), DEL and bytes that are
// not part of valid UTF-8 become \xNN escapes (a binary file or a hostile name never reaches the terminal as
// raw bytes); at most max_chars characters, then "...".
std::string printable(std::string_view s, std::size_t max_chars = 2000);

// True when `s` is UTF-8 text: no NUL or other control characters except newline, tab and carriage
// return, and no invalid UTF-8 sequence (a binary file is refused without echoing it).
bool is_text(std::string_view s);

}  // namespace common
