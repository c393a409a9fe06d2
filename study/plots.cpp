#include "study/plots.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "dem/checkpoint.hpp"

extern char** environ;

namespace study {

namespace fs = std::filesystem;

std::string palette(std::size_t i) {
  static const char* p[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                            "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  return p[i % (sizeof(p) / sizeof(p[0]))];
}

std::string find_on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (!path) return "";
  std::stringstream ss(path);
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) dir = ".";
    const std::string candidate = dir + "/" + name;
    if (::access(candidate.c_str(), X_OK) == 0 && !fs::is_directory(candidate)) return candidate;
  }
  return "";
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

std::string gnuplot_quote(const std::string& s) {
  // A single-quoted gnuplot string interprets nothing but '' inside; what could still end it is a line
  // break (gnuplot reads the rest as the next command): every control character becomes a space, so a
  // title or label is always data, never a command.
  std::string o = "'";
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\'')
      o += "''";
    else if (u < 0x20 || u == 0x7f)
      o += ' ';
    else
      o += c;
  }
  return o + "'";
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

bool run_gnuplot(const std::string& gnuplot, const std::string& svg,
                 const std::function<std::string(const std::string&)>& script, std::string& error) {
  fs::create_directories(fs::path(svg).parent_path());
  const std::string tmp = svg + ".tmp", gp = svg + ".gp.tmp", log = svg + ".log.tmp";
  dem::write_file_atomic(gp, script(tmp));
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  std::string exe = gnuplot;
  std::vector<char*> argv{exe.data(), const_cast<char*>(gp.c_str()), nullptr};
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  int status = 0;
  const bool ran = rc == 0 && waitpid(pid, &status, 0) == pid;
  std::error_code ec;
  const bool ok = ran && WIFEXITED(status) && WEXITSTATUS(status) == 0 && fs::file_size(tmp, ec) > 0 && !ec;
  if (ok) {
    fs::rename(tmp, svg);
  } else {
    std::ifstream in(log);
    std::string first;
    std::getline(in, first);
    error = !ran ? "could not start " + exe
                 : fmt::format("gnuplot failed (exit {}){}", WIFEXITED(status) ? WEXITSTATUS(status) : -1,
                               first.empty() ? "" : ": " + first);
  }
  fs::remove(tmp, ec);
  fs::remove(gp, ec);
  fs::remove(log, ec);
  return ok;
}

bool Plotter::run(const Figure& f, std::string& error) const {
  return run_gnuplot(
      settings_.gnuplot, (fs::path(fig_dir_) / f.file).string(),
      [&](const std::string& tmp) { return gnuplot_script(f, tmp); }, error);
}

std::string Plotter::render(const Figure& f, const std::string& caption,
                            std::vector<std::string>& warnings) const {
  std::string error = settings_.disabled_reason;
  if (enabled()) {
    try {
      if (run(f, error)) return fmt::format("![{}]({}/{})\n\n*{}*\n", caption, rel_dir_, f.file, caption);
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  warnings.push_back("figure " + f.file + " not drawn: " + error);
  return fmt::format("> **Warning: figure `{}` not drawn** ({}). {}\n", f.file, error, caption);
}

}  // namespace study
