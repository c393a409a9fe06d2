// SVG figures of the study report, drawn by gnuplot (gnuplot-nox, terminal `svg size 800,500 dynamic`).
// Each figure is one gnuplot script with inline data blocks; the SVG is written to a temporary name and
// renamed, so a figure on disk is always complete. Without gnuplot (not on PATH, disabled by the
// environment variable RINGSHEAR_NO_GNUPLOT=1 or by the caller, or failing) a figure becomes a warning
// line in the report and in the caller's warnings.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace study {

struct Curve {
  std::string title;
  std::vector<double> x, y;  // non-finite points are dropped
  std::string color = "#1f77b4";
  int dash = 1;  // gnuplot dash type: 1 solid, 2 dashed, 3 dotted, ...
  double width = 2.0;
};

struct Panel {
  std::string title, xlabel, ylabel;  // plain text (the terminal is noenhanced: "ε_v" stays as written)
  std::vector<Curve> curves;
  std::string key = "bottom right";
  std::string xrange, yrange;  // gnuplot ranges, e.g. "[0:1]"; empty: autoscale
};

struct Figure {
  std::string file;           // file name inside the figure folder, e.g. "fig3_200kPa.svg"
  std::string title;          // plain text
  std::vector<Panel> panels;  // side by side
};

struct PlotSettings {
  std::string gnuplot;          // executable; empty: figures off
  std::string disabled_reason;  // why figures are off
};
// gnuplot from PATH unless `force_off` or RINGSHEAR_NO_GNUPLOT is set to a non-empty value other than 0.
PlotSettings detect_gnuplot(bool force_off);
std::string find_on_path(const std::string& name);  // "" when not found

std::string gnuplot_script(const Figure& f, const std::string& svg_path);

// Runs gnuplot on script(tmp_svg) and renames tmp_svg to svg when gnuplot succeeded and wrote it, so
// that a figure on disk is always complete; otherwise false with the reason in `error`.
bool run_gnuplot(const std::string& gnuplot, const std::string& svg,
                 const std::function<std::string(const std::string&)>& script, std::string& error);
std::string gnuplot_quote(const std::string& s);  // '...' with '' for ', control characters as spaces

class Plotter {
 public:
  // fig_dir: where the SVGs go; rel_dir: the same folder relative to the report.
  Plotter(PlotSettings settings, std::string fig_dir, std::string rel_dir);
  // Markdown for the figure: an image link when the SVG was written, else a warning line (also
  // appended to `warnings`).
  std::string render(const Figure& f, const std::string& caption, std::vector<std::string>& warnings) const;
  bool enabled() const { return !settings_.gnuplot.empty(); }

 private:
  bool run(const Figure& f, std::string& error) const;
  PlotSettings settings_;
  std::string fig_dir_, rel_dir_;
};

// Colour of the i-th curve of a panel (a fixed qualitative palette).
std::string palette(std::size_t i);

}  // namespace study
