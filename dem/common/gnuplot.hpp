// gnuplot as a program: found on PATH, given a whole script, its SVG renamed into place only when it
// succeeded (a figure on disk is always complete). The figure layouts live with the reports.
#pragma once

#include <functional>
#include <string>

namespace common {

std::string find_on_path(const std::string& name);  // "" when not found

// Runs gnuplot on script(tmp_svg) and renames tmp_svg to svg when gnuplot succeeded and wrote it;
// otherwise false with the reason (and gnuplot's first line of output) in `error`.
bool run_gnuplot(const std::string& gnuplot, const std::string& svg,
                 const std::function<std::string(const std::string&)>& script, std::string& error);

std::string gnuplot_quote(const std::string& s);  // '...' with '' for ', control characters as spaces

}  // namespace common
