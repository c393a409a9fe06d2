#include "calibration/objective.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <set>

#include "calibration/evaluations.hpp"
#include "dem/common/files.hpp"
#include "dem/common/strings.hpp"
#include "dem/common/toml_input.hpp"
#include "dem/ringshear/case_record.hpp"
#include "dem/ringshear/config_toml.hpp"

namespace calib {

namespace fs = std::filesystem;
namespace rs = dem::ringshear;
using common::InputError;

namespace {

constexpr const char* kPlanName = "cases";

// The four friction keys whose preparation value can be fixed (preparation.<pair>_<mu|mu_r>).
std::string preparation_key(const std::string& key) {
  for (const char* pair : {"ball_ball", "ball_wall"})
    for (const char* m : {"mu", "mu_r"})
      if (key == std::string("contact.") + pair + "." + m)
        return std::string("preparation.") + pair + "_" + m;
  return "";
}

// The value of a free key in a resolved config, in the key's unit (NaN if it is not a number that is set).
double config_value(const rs::RingShearConfig& c, const std::string& key) {
  return rs::config_number(c, key).value_or(std::nan(""));
}

}  // namespace

Evaluator::Evaluator(Settings s, TargetSet targets, study::RunOptions run, bool mpi)
    : s_(std::move(s)), t_(std::move(targets)), run_(std::move(run)), mpi_(mpi) {
  cases_ = t_.cases();
  if (run_.out_root.empty()) run_.out_root = s_.out_dir;
  auto first_line = [&](const TargetCase& c) {
    for (const Target& t : t_.targets)
      if (t.c == c) return t.line;
    return 0;
  };
  bool rolling_free = false;
  for (const auto& f : s_.free) rolling_free = rolling_free || f.key == "contact.ball_ball.mu_r";
  for (std::size_t c = 0; c < cases_.size(); ++c) {
    const int line = first_line(cases_[c]);
    rs::Overrides o = s_.set;
    auto tag = [&](const std::string& k, const std::string& v) { o.push_back({k, v, t_.file, line}); };
    tag("loading.normal_stress_kPa", rs::toml_number(cases_[c].normal_stress_kPa));
    tag("loading.shear_rate_deg_per_s", rs::toml_number(cases_[c].shear_rate_deg_per_s));
    if (cases_[c].specimen == SpecimenKind::SP) {
      tag("contact.ball_ball.mu_r", "0.0");
      tag("contact.ball_wall.mu_r", "0.0");
    }
    rs::RingShearConfig ref;
    try {
      ref = rs::read_config(s_.base_file, o);
    } catch (const InputError& e) {
      throw InputError(
          t_.file, line, e.key,
          "the base config " + s_.base_file + " cannot express case " + cases_[c].label() + ": " + e.reason);
    }
    if (cases_[c].specimen == SpecimenKind::RF) {
      if (ref.contact.rolling == dem::RollingModel::none)
        throw InputError(t_.file, line, "specimen",
                         "RF case, but the base config " + s_.base_file +
                             " has contact.rolling_model = \"none\" (set rrlinear or constant_torque)");
      if (!rolling_free && !(ref.contact.ball_ball.mu_r > 0))
        throw InputError(t_.file, line, "specimen",
                         "RF case, but mu_r = 0 in the base config " + s_.base_file +
                             " and it is not free: free contact.ball_ball.mu_r or set it in the base");
    }
    std::vector<double> v;  // the free keys' values in this case's reference (for the preparation keys)
    for (const auto& f : s_.free) v.push_back(config_value(ref, f.key));
    reference_free_.push_back(std::move(v));
    reference_.push_back(ref);
  }
  // every case must resolve at the start and at both corners of the box; say which free keys change what
  // the packing mode shares (those get no common random numbers)
  const auto base = base_values();
  std::vector<double> lo, hi, start;
  for (std::size_t k = 0; k < s_.free.size(); ++k) {
    lo.push_back(s_.free[k].lo);
    hi.push_back(s_.free[k].hi);
    if (!s_.free[k].start_given) {
      const double b = base[k];
      s_.free[k].start = std::isfinite(b) && b >= lo[k] && b <= hi[k] ? b : 0.5 * (lo[k] + hi[k]);
    }
    start.push_back(s_.free[k].start);
  }
  auto shared_key = [&](const rs::RingShearConfig& cfg) {
    return s_.packing == Packing::deposit ? rs::deposit_key(cfg) : rs::specimen_key(cfg);
  };
  for (std::size_t c = 0; c < cases_.size(); ++c) {
    for (const auto* p : {&start, &lo, &hi}) {
      try {
        (void)case_config(c, *p, 0);
      } catch (const InputError& e) {
        throw InputError(e.file, e.line, e.key,
                         e.reason + " (case " + cases_[c].label() + " at the " +
                             (p == &start ? "start"
                              : p == &lo  ? "lower bounds"
                                          : "upper bounds") +
                             ")");
      }
    }
    if (!s_.check_set.empty()) {
      try {
        (void)case_config(c, start, 0, true);
      } catch (const InputError& e) {
        throw InputError(e.file, e.line, e.key,
                         e.reason + " (case " + cases_[c].label() + " with the check settings)");
      }
    }
    if (s_.packing == Packing::own) continue;
    for (std::size_t k = 0; k < s_.free.size(); ++k) {
      std::vector<double> q = start;
      q[k] = q[k] == lo[k] ? hi[k] : lo[k];
      if (shared_key(case_config(c, q, 0)) != shared_key(case_config(c, start, 0))) {
        const std::string n = "free parameter " + s_.free[k].key + " changes the " +
                              (s_.packing == Packing::deposit ? "deposited bed" : "prepared specimen") +
                              ": every value prepares its own (no common random numbers for it)";
        bool have = false;
        for (const auto& x : notes_) have = have || x == n;
        if (!have) notes_.push_back(n);
      }
    }
  }
  if (s_.packing == Packing::specimen)
    notes_.push_back(
        "common random numbers (packing = specimen): every specimen is prepared at the base friction "
        "(preparation.*_mu settings) and sheared at the trial friction, so all parameter sets shear the same "
        "specimens; the friction changes when shear starts, which the specimen feels as a perturbation");
  if (s_.packing == Packing::deposit)
    notes_.push_back(
        "common random numbers (packing = deposit): every parameter set starts from the same deposited bed "
        "(made at the base friction, preparation.deposit_*_mu), then lowers the platen, equilibrates and "
        "consolidates it at its own friction, as the paper's protocol does");
  if (s_.packing == Packing::own)
    notes_.push_back(
        "packing = own: every parameter set prepares its own specimen from the cloud (no common "
        "random numbers; the objective carries the packing noise)");
  if (s_.packings > 1)
    notes_.push_back("every evaluation averages its metrics over " + std::to_string(s_.packings) +
                     " packings (case.seed = base seed + offset x " + std::to_string(s_.packings) +
                     " + j, j < " + std::to_string(s_.packings) +
                     "), so one packing's idiosyncrasy does not become the objective's; the replicate noise "
                     "is then the noise of such a mean");
}

std::vector<double> Evaluator::base_values() const {
  std::vector<double> v;
  // the base file's own values (not a target case's: an SP case has mu_r = 0)
  const rs::RingShearConfig ref = rs::read_config(s_.base_file, s_.set);
  for (const auto& f : s_.free) v.push_back(config_value(ref, f.key));
  return v;
}

rs::Overrides Evaluator::case_overrides(std::size_t c, const std::vector<double>& p, int seed_offset,
                                        bool check) const {
  const TargetCase& tc = cases_[c];
  const rs::RingShearConfig& ref = reference_[c];
  rs::Overrides o = s_.set;
  auto add = [&](const std::string& k, const std::string& v, const std::string& origin) {
    o.push_back({k, v, origin, 0});
  };
  add("loading.normal_stress_kPa", rs::toml_number(tc.normal_stress_kPa), t_.file);
  add("loading.shear_rate_deg_per_s", rs::toml_number(tc.shear_rate_deg_per_s), t_.file);
  if (tc.specimen == SpecimenKind::SP) {
    add("contact.ball_ball.mu_r", "0.0", t_.file);
    add("contact.ball_wall.mu_r", "0.0", t_.file);
  }
  for (std::size_t k = 0; k < s_.free.size(); ++k) {
    const FreeParam& f = s_.free[k];
    if (tc.specimen == SpecimenKind::SP && f.is_rolling()) continue;  // ideal spheres keep mu_r = 0
    add(f.key, rs::toml_number(p[k]), "free parameter " + f.key);
    const std::string pk = preparation_key(f.key);
    if (pk.empty()) continue;
    const std::string base = rs::toml_number(reference_free_[c][k]);
    if (s_.packing == Packing::specimen) add(pk, base, "common specimen for " + f.key);
    // the deposition has no rolling resistance: only mu matters to it
    if (s_.packing == Packing::deposit && !f.is_rolling())
      add("preparation.deposit_" + pk.substr(std::string("preparation.").size()), base,
          "common deposit for " + f.key);
  }
  if (seed_offset != 0) add("case.seed", std::to_string(ref.seed + seed_offset), "replicate packing");
  if (check) o.insert(o.end(), s_.check_set.begin(), s_.check_set.end());
  return o;
}

rs::RingShearConfig Evaluator::case_config(std::size_t c, const std::vector<double>& p, int seed_offset,
                                           bool check) const {
  rs::RingShearConfig cfg = rs::read_config(s_.base_file, case_overrides(c, p, seed_offset, check));
  cfg.name = kPlanName;
  return cfg;
}

std::vector<int> Evaluator::packing_offsets(int seed_offset) const {
  std::vector<int> v;
  for (int j = 0; j < s_.packings; ++j) v.push_back(seed_offset * s_.packings + j);
  return v;
}

std::vector<Evaluation> Evaluator::evaluate_seeds(const std::vector<double>& p, const std::vector<int>& seeds,
                                                  Purpose purpose) {
  std::vector<std::pair<std::vector<double>, int>> points;
  for (int s : seeds) points.emplace_back(p, s);
  return run_batch(points, purpose);
}

std::vector<Evaluation> Evaluator::evaluate(const std::vector<std::vector<double>>& ps, Purpose purpose,
                                            int seed_offset) {
  std::vector<std::pair<std::vector<double>, int>> points;
  for (const auto& p : ps) points.emplace_back(p, seed_offset);
  return run_batch(points, purpose);
}

std::vector<Evaluation> Evaluator::run_batch(const std::vector<std::pair<std::vector<double>, int>>& points,
                                             Purpose purpose) {
  // one study plan for every case of every point: they all run together
  study::Plan plan;
  plan.name = kPlanName;
  plan.sweep_file = s_.config_file.empty() ? t_.file : s_.config_file;
  plan.base_file = s_.base_file;
  std::set<std::string> ids;
  std::vector<Evaluation> evs;
  std::vector<std::vector<std::string>> packing_ids;  // per point: packing-major, then target case
  for (const auto& [p, seed] : points) {
    Evaluation ev;
    ev.index = static_cast<int>(history_.size() + evs.size() + 1);
    ev.purpose = purpose;
    ev.seed_offset = seed;
    ev.p = p;
    // the point's packings (with one packing, the seed offset itself), packing-major
    std::vector<std::string> all;
    for (const int offset : packing_offsets(seed))
      for (std::size_t c = 0; c < cases_.size(); ++c) {
        const bool first = all.size() < cases_.size();
        study::Case sc;
        sc.overrides = case_overrides(c, p, offset, purpose == Purpose::check || purpose == Purpose::mapped);
        sc.config = rs::read_config(s_.base_file, sc.overrides);
        sc.config.name = kPlanName;
        sc.config_hash = rs::config_hash(sc.config);
        sc.specimen_key = rs::specimen_key(sc.config);
        sc.id = cases_[c].label() + "-" + sc.config_hash.substr(0, 10);
        if (first) ev.case_ids.push_back(sc.id);
        all.push_back(sc.id);
        if (ids.insert(sc.id).second) plan.cases.push_back(std::move(sc));
      }
    ev.case_runs = static_cast<int>(all.size());
    packing_ids.push_back(std::move(all));
    evs.push_back(std::move(ev));
  }
  study::RunOptions ro = run_;
  const std::string runner_log = run_.out_root + "/runner.log";
  ro.log = [runner_log](const std::string& s) {
    if (FILE* f = std::fopen(runner_log.c_str(), "a")) {
      std::fprintf(f, "%s\n", s.c_str());
      std::fclose(f);
    }
  };
  fs::create_directories(run_.out_root);
  const auto t0 = std::chrono::steady_clock::now();
  const study::StudyOutcome so = mpi_ ? study::run_study_mpi(plan, ro) : study::run_study(plan, ro);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const int ran = so.cases - so.cached;
  sims_ += ran;
  wall_ += wall;

  // metrics of every case of the batch, from the records the study returns
  std::map<std::string, rs::Metrics> metrics;
  std::map<std::string, std::string> failures;
  for (const study::CaseOutcome& o : so.records) {
    if (o.complete())
      metrics[o.id] = *o.record.metrics;
    else
      failures[o.id] = o.state_text();
  }
  int left = ran;  // the cases run are attributed to the first evaluations that needed them
  for (std::size_t e = 0; e < evs.size(); ++e) {
    Evaluation& ev = evs[e];
    ev.wall_s = wall / static_cast<double>(evs.size());
    ev.J = 0.0;
    for (const Target& t : t_.targets) {
      std::size_t c = 0;
      while (!(cases_[c] == t.c)) ++c;
      // the mean over the point's packings (any failed or undefined one makes it undefined)
      std::string id = ev.case_ids[c];
      double y = 0.0;
      for (int j = 0; j < s_.packings && std::isfinite(y); ++j) {
        id = packing_ids[e][static_cast<std::size_t>(j) * cases_.size() + c];
        y += failures.count(id) ? std::nan("") : metrics[id].get(t.metric);  // a target's metric name
      }
      y /= static_cast<double>(s_.packings);
      ev.y.push_back(y);
      if (!std::isfinite(y)) {
        ev.ok = false;
        if (ev.failure.empty())
          ev.failure =
              id + ": " + (failures.count(id) ? failures[id] : "metric " + t.metric + " is not finite");
      } else {
        const double r = (y - t.value) / t.sigma;
        ev.J += r * r;
      }
    }
    if (!ev.ok) ev.J = kFailedJ;
    ev.simulations = std::min<int>(left, ev.case_runs);
    ev.cached = ev.case_runs - ev.simulations;
    left -= ev.simulations;
    history_.push_back(ev);
    if (log) {
      std::string s = "eval " + std::to_string(ev.index) + " [" + to_string(ev.purpose) +
                      (ev.seed_offset ? " seed+" + std::to_string(ev.seed_offset) : "") + "]";
      for (std::size_t k = 0; k < s_.free.size(); ++k)
        s += " " + s_.free[k].name() + "=" + common::number_text(ev.p[k]);
      char b[128];
      std::snprintf(b, sizeof b, "  J = %.6g  (%d run, %d cached, %.0f s)", ev.J, ev.simulations, ev.cached,
                    ev.wall_s);
      s += b;
      if (!ev.ok) s += "  FAILED: " + ev.failure;
      log(s);
    }
  }
  write_csv();
  return evs;
}

void Evaluator::write_csv() const {
  if (!write_files) return;
  EvaluationsTable t;
  for (const auto& f : s_.free) t.free_keys.push_back(f.key);
  for (const Target& x : t_.targets) t.outputs.push_back(x.c.label() + ":" + x.metric);
  for (const auto& ev : history_) {
    EvaluationRow r;
    r.index = ev.index;
    r.purpose = to_string(ev.purpose);
    r.seed_offset = ev.seed_offset;
    r.p = ev.p;
    r.J = ev.J;
    r.status = ev.ok ? "ok" : "failed";
    r.simulations = ev.simulations;
    r.cached = ev.cached;
    r.wall_s = ev.wall_s;
    r.y = ev.y;
    t.rows.push_back(std::move(r));
  }
  fs::create_directories(run_.out_root);
  common::write_file_atomic(run_.out_root + "/evaluations.csv", evaluations_csv(t));
}

}  // namespace calib
