// Small string helpers shared by the layers above the engine.
#pragma once

#include <string>
#include <vector>

namespace common {

// Fields of `s` between separators, empty fields kept ("a;;b" -> a, "", b); an empty `s` has none.
std::vector<std::string> split(const std::string& s, char sep);
// The same without the empty fields ("-a--b-" -> a, b).
std::vector<std::string> split_nonempty(const std::string& s, char sep);

// `v` as %.10g: how numbers go into the project's CSV, status and label text.
std::string number_text(double v);

// `v` without one pair of enclosing double quotes (a TOML string as written: "\"SP\"" -> "SP").
std::string unquote(const std::string& v);

}  // namespace common
