#include "study/summary.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "dem/common/csv.hpp"
#include "dem/common/enum_names.hpp"
#include "dem/common/files.hpp"
#include "dem/common/strings.hpp"

namespace study {

namespace rs = dem::ringshear;

namespace {

// the provenance columns, in file order
constexpr const char* kProvenance[] = {"config_hash", "specimen_key", "seed",   "dt_s",
                                       "commit",      "wall_s",       "threads"};

std::string wall_text(double w) {
  if (std::isnan(w)) return "";
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", w);
  return b;
}

std::string g10(double v) {
  return std::isnan(v) ? "" : common::number_text(v);
}

bool is_metric_name(const std::string& s) {
  const auto names = rs::metric_names();
  return std::find(names.begin(), names.end(), s) != names.end();
}

}  // namespace

double SummaryRow::metric(const std::string& name) const {
  if (!metrics) {
    (void)rs::Metrics{}.get(name);  // an unknown name throws all the same
    return kUnset;
  }
  const double v = metrics->get(name);
  return std::find(absent.begin(), absent.end(), name) != absent.end() ? kUnset : v;
}

std::string SummaryRow::axis(const std::string& key) const {
  for (const auto& [k, v] : axes)
    if (k == key) return v;
  return "";
}

std::string SummaryRow::text(const std::string& column) const {
  if (column == "case_id") return case_id;
  if (column == "status") return status ? rs::to_string(*status) : "";
  if (column == "reason") return reason;
  if (column == "config_hash") return config_hash;
  if (column == "specimen_key") return specimen_key;
  if (column == "seed") return seed ? std::to_string(*seed) : "";
  if (column == "dt_s") return g10(dt_s);
  if (column == "commit") return commit;
  if (column == "wall_s") return wall_text(wall_s);
  if (column == "threads") return g10(threads);
  if (is_metric_name(column)) {
    if (!metrics || std::find(absent.begin(), absent.end(), column) != absent.end()) return "";
    return common::number_text(metrics->get(column));
  }
  return axis(column);
}

std::string summary_csv(const Summary& s) {
  const auto metrics = rs::metric_names();
  std::string o = "case_id,status,reason";
  for (const auto& a : s.axes) o += "," + a;
  for (const auto& m : metrics) o += "," + m;
  for (const char* p : kProvenance) o += std::string(",") + p;
  o += "\n";
  for (const SummaryRow& r : s.rows) {
    o += common::csv_cell(r.case_id) + "," + r.text("status") + "," + common::csv_cell(r.reason);
    for (const auto& a : s.axes) o += "," + common::csv_cell(r.axis(a));
    for (const auto& m : metrics) o += "," + r.text(m);
    for (const char* p : kProvenance) o += "," + common::csv_cell(r.text(p));
    o += "\n";
  }
  return o;
}

Summary parse_summary_csv(const std::string& text) {
  const auto records = common::parse_csv(text);
  Summary s;
  if (records.empty()) return s;
  const std::vector<std::string>& h = records[0];
  const auto reason = std::find(h.begin(), h.end(), "reason");
  if (reason != h.end())
    for (auto it = reason + 1; it != h.end() && !is_metric_name(*it); ++it)
      if (std::find(std::begin(kProvenance), std::end(kProvenance), *it) == std::end(kProvenance))
        s.axes.push_back(*it);
  for (std::size_t r = 1; r < records.size(); ++r) {
    const auto& cells = records[r];
    if (cells.size() > h.size())
      throw std::runtime_error("row " + std::to_string(r + 1) + " has " + std::to_string(cells.size()) +
                               " cells, the header " + std::to_string(h.size()));
    auto cell = [&](const std::string& name) -> std::string {
      for (std::size_t c = 0; c < cells.size(); ++c)
        if (h[c] == name) return cells[c];
      return "";
    };
    auto has = [&](const std::string& name) { return std::find(h.begin(), h.end(), name) != h.end(); };
    SummaryRow row;
    row.case_id = cell("case_id");
    if (const std::string w = cell("status"); !w.empty()) {
      row.status = common::value_named(rs::kRunStatusNames, w);
      if (!row.status)
        throw std::runtime_error("row " + std::to_string(r + 1) + ": unknown status '" + w + "' (one of " +
                                 common::name_list(rs::kRunStatusNames) + ")");
    }
    row.reason = cell("reason");
    for (const auto& a : s.axes) row.axes.emplace_back(a, cell(a));
    // metrics: the row has them when any metric column has a cell value
    rs::Metrics m;
    bool any = false;
    m.visit_fields([&](const char* k, double& f, const char*) {
      const std::string v = has(k) ? cell(k) : "";
      if (v.empty()) {
        row.absent.emplace_back(k);
      } else {
        f = common::parse_number(v);
        any = true;
      }
    });
    if (any)
      row.metrics = m;
    else
      row.absent.clear();
    row.config_hash = cell("config_hash");
    row.specimen_key = cell("specimen_key");
    if (const std::string v = cell("seed"); !v.empty()) {
      const double x = common::parse_number(v);
      if (std::isfinite(x)) row.seed = static_cast<std::int64_t>(x);
    }
    row.dt_s = common::parse_number(cell("dt_s"));
    row.commit = cell("commit");
    row.wall_s = common::parse_number(cell("wall_s"));
    row.threads = common::parse_number(cell("threads"));
    s.rows.push_back(std::move(row));
  }
  return s;
}

Summary read_summary(const std::string& path) {
  const std::string text = common::read_text(path);
  try {
    return parse_summary_csv(text);
  } catch (const std::runtime_error& e) {
    throw common::FileError(path + ": " + e.what());
  }
}

}  // namespace study
