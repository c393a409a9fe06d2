#include "calibration/evaluations.hpp"

#include <cmath>
#include <cstdio>

#include "dem/common/csv.hpp"
#include "dem/common/strings.hpp"
#include "dem/ringshear/config_toml.hpp"

namespace calib {

double EvaluationsTable::value(std::size_t r, const std::string& key) const {
  for (std::size_t k = 0; k < free_keys.size(); ++k)
    if (free_keys[k] == key) return k < rows[r].p.size() ? rows[r].p[k] : EvaluationRow::kUnset;
  return EvaluationRow::kUnset;
}

std::string evaluations_csv(const EvaluationsTable& t) {
  std::string o = "eval,purpose,seed_offset";
  for (const auto& k : t.free_keys) o += "," + common::csv_cell(k);
  o += ",J,status,simulations,cached,wall_s";
  for (const auto& y : t.outputs) o += "," + common::csv_cell(y);
  o += "\n";
  for (const EvaluationRow& e : t.rows) {
    o += std::to_string(e.index) + "," + common::csv_cell(e.purpose) + "," + std::to_string(e.seed_offset);
    for (double x : e.p) o += "," + dem::ringshear::toml_number(x);
    char b[96];
    std::snprintf(b, sizeof b, ",%.10g,%s,%d,%d,%.1f", e.J, e.status.c_str(), static_cast<int>(e.simulations),
                  static_cast<int>(e.cached), e.wall_s);
    o += b;
    for (double y : e.y) o += "," + (std::isfinite(y) ? common::number_text(y) : std::string());
    o += "\n";
  }
  return o;
}

std::optional<EvaluationsTable> parse_evaluations_csv(const std::string& text) {
  const auto records = common::parse_csv(text);
  if (records.empty()) return std::nullopt;
  const std::vector<std::string>& h = records[0];
  auto column = [&](const char* name) {
    for (std::size_t k = 0; k < h.size(); ++k)
      if (h[k] == name) return static_cast<int>(k);
    return -1;
  };
  const int ev = column("eval"), pu = column("purpose"), so = column("seed_offset"), jc = column("J"),
            st = column("status"), si = column("simulations"), ca = column("cached"), wc = column("wall_s");
  if (so < 0 || jc < 0 || jc < so) return std::nullopt;
  EvaluationsTable t;
  for (int k = so + 1; k < jc; ++k) t.free_keys.push_back(h[static_cast<std::size_t>(k)]);
  if (wc >= 0)
    for (std::size_t k = static_cast<std::size_t>(wc) + 1; k < h.size(); ++k) t.outputs.push_back(h[k]);
  for (std::size_t r = 1; r < records.size(); ++r) {
    const auto& rec = records[r];
    auto cell = [&](int c) {
      return c >= 0 && static_cast<std::size_t>(c) < rec.size() ? rec[c] : std::string();
    };
    auto number = [&](int c) { return common::parse_number(cell(c)); };
    EvaluationRow e;
    const double index = number(ev), offset = number(so);
    e.index = std::isfinite(index) ? static_cast<int>(index) : 0;
    e.purpose = cell(pu);
    e.seed_offset = std::isfinite(offset) ? static_cast<int>(offset) : 0;
    for (int k = so + 1; k < jc; ++k) e.p.push_back(number(k));
    e.J = number(jc);
    e.status = cell(st);
    e.simulations = number(si);
    e.cached = number(ca);
    e.wall_s = number(wc);
    if (wc >= 0)
      for (std::size_t k = static_cast<std::size_t>(wc) + 1; k < h.size(); ++k)
        e.y.push_back(number(static_cast<int>(k)));
    t.rows.push_back(std::move(e));
  }
  return t;
}

}  // namespace calib
