#include "study/plots.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>

#include "dem/common/gnuplot.hpp"

namespace study {

namespace fs = std::filesystem;
using common::find_on_path;
using common::gnuplot_quote;

std::string palette(std::size_t i) {
  static const char* p[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                            "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  return p[i % (sizeof(p) / sizeof(p[0]))];
}

PlotSettings detect_gnuplot(bool force_off) {
  PlotSettings s;
  const char* env = std::getenv("RINGSHEAR_NO_GNUPLOT");
  if (force_off) {
    s.disabled_reason = "figures disabled by the caller";
  } else if (env && *env && std::string(env) != "0") {
    s.disabled_reason = "figures disabled by RINGSHEAR_NO_GNUPLOT";
  } else {
    s.gnuplot = find_on_path("gnuplot");
    if (s.gnuplot.empty()) s.disabled_reason = "gnuplot not found on PATH (Debian package gnuplot-nox)";
  }
  return s;
}

namespace {
bool has_points(const Curve& c) {
  for (std::size_t k = 0; k < c.x.size() && k < c.y.size(); ++k)
    if (std::isfinite(c.x[k]) && std::isfinite(c.y[k])) return true;
  return false;
}

std::string data_block(const std::string& name, const Curve& c) {
  std::string o = name + " << EOD\n";
  for (std::size_t k = 0; k < c.x.size() && k < c.y.size(); ++k)
    if (std::isfinite(c.x[k]) && std::isfinite(c.y[k])) o += fmt::format("{:.10g} {:.10g}\n", c.x[k], c.y[k]);
  return o + "EOD\n";
}

std::string panel_commands(const Panel& p, std::size_t ip) {
  std::string o = "set autoscale\nset title " + gnuplot_quote(p.title) + "\nset xlabel " +
                  gnuplot_quote(p.xlabel) + "\nset ylabel " + gnuplot_quote(p.ylabel) + "\nset key " + p.key +
                  " noenhanced\n";
  if (!p.xrange.empty()) o += "set xrange " + p.xrange + "\n";
  if (!p.yrange.empty()) o += "set yrange " + p.yrange + "\n";
  std::vector<std::string> items;
  for (std::size_t ic = 0; ic < p.curves.size(); ++ic) {
    const Curve& c = p.curves[ic];
    if (!has_points(c)) continue;
    items.push_back(fmt::format("$d{}_{} using 1:2 with lines lw {} lc rgb {} dt {} title {}", ip, ic,
                                c.width, gnuplot_quote(c.color), c.dash, gnuplot_quote(c.title)));
  }
  if (items.empty())
    return o +
           "set label 1 'no data' at graph 0.5,0.5 center\nset xrange [0:1]\nset yrange [0:1]\n"
           "plot 2 notitle\nunset label 1\n";
  o += "plot ";
  for (std::size_t k = 0; k < items.size(); ++k) o += (k ? ", \\\n     " : "") + items[k];
  return o + "\n";
}
}  // namespace

std::string gnuplot_script(const Figure& f, const std::string& svg_path) {
  std::string o =
      "set encoding utf8\nset terminal svg size 800,500 dynamic noenhanced font 'Helvetica,11' "
      "background rgb 'white'\nset output " +
      gnuplot_quote(svg_path) + "\nset grid\n";
  for (std::size_t ip = 0; ip < f.panels.size(); ++ip)
    for (std::size_t ic = 0; ic < f.panels[ip].curves.size(); ++ic)
      if (has_points(f.panels[ip].curves[ic]))
        o += data_block(fmt::format("$d{}_{}", ip, ic), f.panels[ip].curves[ic]);
  o += fmt::format("set multiplot layout 1,{} title {}\n", f.panels.size(), gnuplot_quote(f.title));
  for (std::size_t ip = 0; ip < f.panels.size(); ++ip) o += panel_commands(f.panels[ip], ip);
  return o + "unset multiplot\nset output\n";
}

Plotter::Plotter(PlotSettings settings, std::string fig_dir, std::string rel_dir)
    : settings_(std::move(settings)), fig_dir_(std::move(fig_dir)), rel_dir_(std::move(rel_dir)) {}

std::string Plotter::render(const Figure& f, const std::string& caption,
                            std::vector<std::string>& warnings) const {
  return render_script(
      f.file, [&](const std::string& svg) { return gnuplot_script(f, svg); }, caption, warnings);
}

std::string Plotter::render_script(const std::string& file,
                                   const std::function<std::string(const std::string&)>& script,
                                   const std::string& caption, std::vector<std::string>& warnings) const {
  std::string error = settings_.disabled_reason;
  if (enabled()) {
    try {
      if (common::run_gnuplot(settings_.gnuplot, (fs::path(fig_dir_) / file).string(), script, error))
        return fmt::format("![{}]({}/{})\n\n*{}*\n", caption, rel_dir_, file, caption);
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  warnings.push_back("figure " + file + " not drawn: " + error);
  return fmt::format("> **Warning: figure `{}` not drawn** ({}). {}\n", file, error, caption);
}

}  // namespace study
