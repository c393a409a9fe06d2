#include "calibration/calibrate.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "dem/common/csv.hpp"
#include "dem/common/files.hpp"
#include "dem/ringshear/config_toml.hpp"
#include "dem/ringshear/provenance.hpp"

namespace calib {

namespace {

std::string g(double v) {
  if (!std::isfinite(v)) return "";
  char b[32];
  std::snprintf(b, sizeof b, "%.8g", v);
  return b;
}

}  // namespace

CalibrationResult run_calibration(Evaluator& ev) {
  const auto t0 = std::chrono::steady_clock::now();
  const Settings& s = ev.settings();
  const std::size_t n = s.free.size();
  std::vector<double> lo(n), hi(n), range(n);
  CalibrationResult r;
  for (std::size_t k = 0; k < n; ++k) {
    lo[k] = s.free[k].lo;
    hi[k] = s.free[k].hi;
    range[k] = hi[k] - lo[k];
    r.start.push_back(s.free[k].start);
  }
  auto to_p = [&](const std::vector<double>& u) {
    std::vector<double> p(n);
    for (std::size_t k = 0; k < n; ++k) p[k] = lo[k] + std::clamp(u[k], 0.0, 1.0) * range[k];
    return p;
  };
  std::vector<double> u0(n);
  for (std::size_t k = 0; k < n; ++k) u0[k] = (r.start[k] - lo[k]) / range[k];

  // 0. the start itself (NLopt's BOBYQA moves a start closer than one initial step to a bound inwards,
  //    so its first evaluation need not be the start)
  const Evaluation first = ev.evaluate({r.start}, Purpose::start)[0];
  r.J_start = first.J;
  r.start_cases = first.case_ids;

  // 1. optimise, in unit coordinates; 2. central differences at the optimum. A DEM objective is rough:
  //    when a central-difference point is better than the optimum, the optimiser stopped in a local dip,
  //    and it restarts from that point with the central-difference step as its first step (at most
  //    `restarts` times).
  const Objective f = [&](const std::vector<double>& u) {
    return ev.evaluate({to_p(u)}, Purpose::optimise)[0].J;
  };
  const std::size_t m = ev.targets().targets.size();
  r.fd_step.resize(n);
  for (std::size_t k = 0; k < n; ++k) r.fd_step[k] = s.fd_step * range[k];
  std::vector<Evaluation> jac_evals;
  const BatchFn batch = [&](const std::vector<std::vector<double>>& pts) {
    std::vector<std::vector<double>> ys;
    jac_evals = ev.evaluate(pts, Purpose::jacobian);
    for (const auto& e : jac_evals) {
      if (!e.ok) throw std::runtime_error("a central-difference case failed: " + e.failure);
      ys.push_back(e.y);
    }
    return ys;
  };
  OptimizerOptions oo = s.optimizer;
  Jacobian jac;
  SurrogateOptions so;              // the surrogate's options and targets (sigma widened by the noise), kept
  std::vector<SurrogateTarget> st;  // for the space mapping after the check
  if (s.optimizer.algorithm == "surrogate") {
    // the Gaussian-process surrogate (surrogate.hpp): a design and infill rounds, each batch run together;
    // its answer, the minimiser of E[J] on the surrogate, is then simulated ("confirm") and is the best point
    r.surrogate = true;
    so = s.surrogate;
    so.max_evaluations = s.optimizer.max_evaluations;
    so.seed = s.optimizer.seed;
    bool design = true;
    const MetricBatchFn model = [&](const std::vector<std::vector<double>>& us) {
      std::vector<std::vector<double>> ps, rows;
      for (const auto& u : us) ps.push_back(to_p(u));
      for (const Evaluation& e : ev.evaluate(ps, design ? Purpose::design : Purpose::infill))
        rows.push_back(e.ok ? e.y : std::vector<double>(m, std::nan("")));
      design = false;
      r.optimiser_evaluations += static_cast<int>(us.size());
      return rows;
    };
    st.clear();
    // an SP case has mu_r = 0 whatever the free rolling parameters say: its metrics' GPs do not see them
    std::vector<int> sp_inputs;
    for (std::size_t k = 0; k < n; ++k)
      if (!s.free[k].is_rolling()) sp_inputs.push_back(static_cast<int>(k));
    for (const Target& t : ev.targets().targets) {
      SurrogateTarget x{t.value, t.sigma, {}};
      if (t.c.specimen == SpecimenKind::SP && sp_inputs.size() < n && !sp_inputs.empty())
        x.inputs = sp_inputs;
      st.push_back(x);
    }
    try {
      r.sur = surrogate_calibrate(model, st, static_cast<int>(n), so);
    } catch (const std::runtime_error& e) {  // too few finished points for a surrogate
      r.warnings.push_back(std::string("the surrogate could not be fitted: ") + e.what());
      r.best = r.start;
      r.J_best = std::nan("");
      r.y_best.assign(m, std::nan(""));
      r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      r.simulations = ev.simulations();
      return r;
    }
    r.termination = r.sur.termination;
    // The packing noise. Under common random numbers every point shears the same specimens, so the GP's
    // nugget is only the noise within one packing, while the targets come from other packings. Replicate
    // packings (seed offsets 0 .. R-1) at the surrogate's optimum give the between-packing sd of every
    // metric; the surrogate is refitted with sigma_i² + sd_i² (no new simulation), so that its optimum
    // and posterior carry that noise (sigma_eff² = sigma_target² + sd² + nugget²).
    {
      std::vector<int> seeds;
      for (int k = 0; k < s.replicates; ++k) seeds.push_back(k);
      std::vector<std::vector<double>> rows;
      for (const Evaluation& e : ev.evaluate_seeds(to_p(r.sur.u_best), seeds, Purpose::noise))
        if (e.ok) rows.push_back(e.y);
      if (rows.size() >= 2) {
        r.noise = replicate_noise(rows);
        for (std::size_t i = 0; i < m; ++i)
          st[i].sigma = std::sqrt(st[i].sigma * st[i].sigma + r.noise.sd[i] * r.noise.sd[i]);
        surrogate_refit(r.sur, st, so);
      } else {
        r.warnings.push_back(
            "fewer than two replicate packings finished at the surrogate's optimum: its J and "
            "posterior ignore the packing noise");
      }
    }
    const Evaluation best = ev.evaluate({to_p(r.sur.u_best)}, Purpose::confirm)[0];
    r.best = best.p;
    r.J_best = best.J;
    r.best_index = best.index;
    r.y_best = best.y;
    r.best_cases = best.case_ids;
    r.successful_evaluations = best.ok ? 1 : 0;
    for (const Evaluation& e : ev.history())
      if (e.ok &&
          (e.purpose == Purpose::design || e.purpose == Purpose::infill || e.purpose == Purpose::start))
        ++r.successful_evaluations;
    if (!best.ok)
      r.warnings.push_back("the simulation at the surrogate's optimum failed (" + best.failure +
                           "): the reported best point is the surrogate's prediction, unconfirmed");
    if (s.sensitivity != Sensitivity::none) jac = central_jacobian(batch, r.best, r.fd_step, lo, hi);
  }
  for (int round = 0; !r.surrogate; ++round) {
    const OptimizerResult o = minimize(f, u0, std::vector<double>(n, 0.0), std::vector<double>(n, 1.0), oo);
    r.termination = o.termination;
    r.optimiser_evaluations += o.evaluations;
    // the best evaluation seen (the optimiser's answer, looked up in the history)
    // (only evaluations whose cases all finished: a failed one has J = kFailedJ and is no answer)
    r.J_best = std::numeric_limits<double>::infinity();
    r.successful_evaluations = 0;
    for (const Evaluation& e : ev.history())
      if ((e.purpose == Purpose::optimise || e.purpose == Purpose::start) && e.ok) {
        ++r.successful_evaluations;
        if (e.J < r.J_best) {
          r.J_best = e.J;
          r.best = e.p;
          r.best_index = e.index;
          r.y_best = e.y;
          r.best_cases = e.case_ids;
        }
      }
    if (r.successful_evaluations == 0) {
      std::string why;
      for (const Evaluation& e : ev.history())
        if (!e.ok) {
          why = e.failure;
          break;
        }
      r.best = r.start;
      r.J_best = std::nan("");
      r.best_index = 0;
      r.best_cases.clear();
      r.y_best.assign(m, std::nan(""));
      r.warnings.push_back("every evaluation failed (" + std::to_string(r.optimiser_evaluations + 1) +
                           " evaluations; the first failure: " + why +
                           "): there is no best point; see the case directories' log.txt");
      r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      r.simulations = ev.simulations();
      return r;
    }
    if (s.sensitivity == Sensitivity::none) break;
    jac = central_jacobian(batch, r.best, r.fd_step, lo, hi);
    const Evaluation* better = nullptr;
    for (const auto& e : jac_evals)
      if (e.ok && e.J < r.J_best && (!better || e.J < better->J)) better = &e;
    if (!better) break;
    std::string where;
    for (std::size_t k = 0; k < n; ++k) where += (k ? ", " : "") + s.free[k].name() + " = " + g(better->p[k]);
    if (round >= s.restarts) {
      r.warnings.push_back("a central-difference point (" + where + ", J = " + g(better->J) +
                           ") is better than the optimum (J = " + g(r.J_best) +
                           "): the objective is rough and the optimiser stopped in a local minimum; more "
                           "restarts (--restarts), --starts or a global --algorithm may find a better one");
      break;
    }
    if (ev.log)
      ev.log("restart " + std::to_string(round + 1) + ": the central-difference point " + where +
             " (J = " + g(better->J) + ") is better than the optimum (J = " + g(r.J_best) + ")");
    for (std::size_t k = 0; k < n; ++k) u0[k] = (better->p[k] - lo[k]) / range[k];
    oo.initial_step.assign(n, s.fd_step);
    ++r.restarts;
  }

  if (s.sensitivity != Sensitivity::none) {
    // 3. noise of every metric over replicate packings at the optimum (seed offsets 0 .. R-1; 0 is cached)
    std::vector<int> seeds;
    for (int k = 0; k < s.replicates; ++k) seeds.push_back(k);
    // (the surrogate measured it already, at its first optimum)
    if (!(r.surrogate && r.noise.n >= 2)) {
      const auto reps = ev.evaluate_seeds(r.best, seeds, Purpose::noise);
      std::vector<std::vector<double>> rows;
      for (const auto& e : reps)
        if (e.ok) rows.push_back(e.y);
      if (rows.size() >= 2)
        r.noise = replicate_noise(rows);
      else
        r.warnings.push_back("fewer than two replicate packings finished: no noise estimate");
    }

    r.jacobian = jac.J;
    r.one_sided = jac.one_sided;
    r.sensitivity = normalised_sensitivities(jac.J, r.best, r.y_best);
    r.step_over_noise =
        Eigen::MatrixXd::Constant(static_cast<Eigen::Index>(m), static_cast<Eigen::Index>(n), std::nan(""));
    std::vector<double> residual(m);
    r.sigma_eff.resize(m);
    for (std::size_t i = 0; i < m; ++i) {
      const Target& t = ev.targets().targets[i];
      const double sd = r.noise.sd.empty() ? 0.0 : r.noise.sd[i];
      r.sigma_eff[i] = std::sqrt(t.sigma * t.sigma + (std::isfinite(sd) ? sd * sd : 0.0));
      residual[i] = r.y_best[i] - t.value;
      for (std::size_t k = 0; k < n; ++k)
        if (sd > 0)
          r.step_over_noise(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) =
              std::abs(jac.J(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) * r.fd_step[k]) / sd;
    }
    r.uncertainty = gauss_newton_uncertainty(jac.J, r.sigma_eff, residual);
    std::vector<std::string> names;
    for (const auto& fp : s.free) names.push_back(fp.name());
    for (const auto& w : identifiability_warnings(names, r.best, lo, hi, r.uncertainty))
      r.warnings.push_back(w);
    for (std::size_t k = 0; k < n; ++k) {
      double best_ratio = 0;
      for (std::size_t i = 0; i < m; ++i) {
        const double x = r.step_over_noise(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k));
        if (std::isfinite(x)) best_ratio = std::max(best_ratio, x);
      }
      if (!r.noise.sd.empty() && best_ratio < 2.0)
        r.warnings.push_back(names[k] + ": the central-difference step " + g(r.fd_step[k]) +
                             " changes no target by more than twice its replicate noise (largest ratio " +
                             g(best_ratio) + "): its sensitivities are noise-dominated; raise fd_step");
    }
  }
  if (s.sensitivity == Sensitivity::morris) {
    MorrisOptions mo;
    mo.levels = s.morris_levels;
    mo.trajectories = s.morris_trajectories;
    const auto design = morris_design(static_cast<int>(n), mo);
    std::vector<std::vector<double>> pts;
    for (const auto& u : design) pts.push_back(scale_to_bounds(u, lo, hi));
    const auto evs = ev.evaluate(pts, Purpose::morris);
    r.morris_outputs.push_back("J");
    for (const Target& t : ev.targets().targets) r.morris_outputs.push_back(t.c.label() + ":" + t.metric);
    for (std::size_t out = 0; out < r.morris_outputs.size(); ++out) {
      std::vector<double> y;
      for (const auto& e : evs) {
        if (!e.ok) throw std::runtime_error("a Morris case failed: " + e.failure);
        y.push_back(out == 0 ? e.J : e.y[out - 1]);
      }
      r.morris.push_back(morris_analyze(design, y, static_cast<int>(n), mo));
    }
    r.morris_trajectories = mo.trajectories;
  }
  // one more point after the search: its J and metrics, or a warning naming what failed
  auto one_point = [&](const std::vector<double>& p, Purpose purpose, const std::string& what, double& J,
                       int& index, std::vector<double>& y) {
    const Evaluation e = ev.evaluate({p}, purpose)[0];
    index = e.index;
    if (e.ok) {
      J = e.J;
      y = e.y;
    } else {
      r.warnings.push_back("the simulation " + what + " failed (" + e.failure + ")");
    }
  };
  // a synthetic recovery: the objective at the known answer, on the fit's own packing, so that the report
  // can tell a search that stopped short of the objective's minimum (J lower at the truth than at the best
  // point) from an objective whose minimum is not at the truth (the targets' bias, packing noise)
  std::vector<double> truth;
  for (const auto& fp : s.free)
    if (std::isfinite(fp.truth)) truth.push_back(fp.truth);
  if (n > 0 && truth.size() == n)
    one_point(truth, Purpose::truth, "at the truth", r.J_truth, r.truth_index, r.y_truth);
  // the check: the best point once more under the check settings (e.g. the full ring after a search in a
  // sector), on the best point's own packings, so that only the settings differ
  if (!s.check_set.empty())
    one_point(r.best, Purpose::check, "of the check at the best point", r.J_check, r.check_index, r.y_check);
  // space mapping (Settings::check_correct; the surrogate only): the check measured the search geometry's
  // bias at its optimum, b = y_check - y_best (same point, same packings); the targets shifted by it and the
  // surrogate refitted (no simulation); the mapped optimum, simulated in the check's geometry, is the answer.
  // The bias carries the packing noise of two means: the check's taken equal to the search's replicate
  // noise, so bias sd = sqrt(2) x noise sd, added to sigma_eff in the refit and in the standard errors
  // (with the search's Jacobian, at its optimum).
  if (s.check_correct && r.surrogate && !r.y_check.empty()) {
    if (r.noise.sd.size() != m || r.y_best.size() != m) {
      r.warnings.push_back("space mapping skipped: the replicate noise at the optimum is unknown");
    } else {
      r.bias.resize(m);
      r.bias_sd.resize(m);
      for (std::size_t i = 0; i < m; ++i) {
        r.bias[i] = r.y_check[i] - r.y_best[i];
        r.bias_sd[i] = std::sqrt(2.0) * r.noise.sd[i];
      }
      try {
        r.mapped_targets = space_mapped_targets(st, r.y_best, r.y_check, r.bias_sd);
        surrogate_refit(r.sur, r.mapped_targets, so);
        r.p_mapped = to_p(r.sur.u_best);
        one_point(r.p_mapped, Purpose::mapped, "of the check at the mapped optimum", r.J_mapped,
                  r.mapped_index, r.y_mapped);
        if (r.jacobian.size() > 0 && !r.y_mapped.empty()) {
          std::vector<double> residual(m);
          for (std::size_t i = 0; i < m; ++i) {
            r.sigma_eff[i] = std::sqrt(r.sigma_eff[i] * r.sigma_eff[i] + r.bias_sd[i] * r.bias_sd[i]);
            residual[i] = r.y_mapped[i] - ev.targets().targets[i].value;
          }
          r.uncertainty = gauss_newton_uncertainty(r.jacobian, r.sigma_eff, residual);
        }
      } catch (const std::exception& e) {
        r.warnings.push_back(std::string("space mapping failed: ") + e.what());
        r.p_mapped.clear();
      }
    }
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.simulations = ev.simulations();
  return r;
}

void write_result_tables(const Evaluator& ev, const CalibrationResult& r, const std::string& dir) {
  const Settings& s = ev.settings();
  const auto& T = ev.targets().targets;
  const std::size_t n = s.free.size();
  // value: the answer (the best point, or with the space mapping the mapped optimum, the search's best then
  // in search_value); truth: the known answer of a synthetic recovery (empty when not given)
  const bool mapped = r.p_mapped.size() == n && n > 0;
  std::string p =
      std::string("key,name,value,std_error,truth,lo,hi,start") + (mapped ? ",search_value" : "") + "\n";
  for (std::size_t k = 0; k < n; ++k) {
    const double se = r.uncertainty.std_error.size() > k ? r.uncertainty.std_error[k] : std::nan("");
    p += s.free[k].key + "," + s.free[k].name() + "," + g(mapped ? r.p_mapped[k] : r.best[k]) + "," + g(se) +
         "," + (std::isfinite(s.free[k].truth) ? g(s.free[k].truth) : "") + "," + g(s.free[k].lo) + "," +
         g(s.free[k].hi) + "," + g(r.start[k]) + (mapped ? "," + g(r.best[k]) : "") + "\n";
  }
  common::write_file_atomic(dir + "/parameters.csv", p);
  // simulated_at_truth: a synthetic recovery's evaluation at the truth (the column only when it was made)
  const bool at_truth = !r.y_truth.empty(), checked = !r.y_check.empty();
  std::string f =
      std::string("line,case,metric,target,sigma,simulated,residual,normalised_residual,noise_sd") +
      (at_truth ? ",simulated_at_truth" : "") + (checked ? ",simulated_check" : "") +
      (mapped ? ",bias,bias_sd,mapped_target,mapped_sigma,simulated_mapped" : "") + "\n";
  for (std::size_t i = 0; i < T.size(); ++i) {
    const double y = r.y_best.size() > i ? r.y_best[i] : std::nan("");
    const double sd = r.noise.sd.size() > i ? r.noise.sd[i] : std::nan("");
    f += std::to_string(T[i].line) + "," + T[i].c.label() + "," + T[i].metric + "," + g(T[i].value) + "," +
         g(T[i].sigma) + "," + g(y) + "," + g(y - T[i].value) + "," + g((y - T[i].value) / T[i].sigma) + "," +
         g(sd) + (at_truth ? "," + g(r.y_truth[i]) : "") + (checked ? "," + g(r.y_check[i]) : "");
    if (mapped)
      f += "," + g(r.bias[i]) + "," + g(r.bias_sd[i]) + "," + g(r.mapped_targets[i].value) + "," +
           g(r.mapped_targets[i].sigma) + "," + (r.y_mapped.size() > i ? g(r.y_mapped[i]) : "");
    f += "\n";
  }
  common::write_file_atomic(dir + "/fit.csv", f);
  if (r.jacobian.size() > 0) {
    std::string t = "case,metric,parameter,dy_dp,normalised,step,step_over_noise,one_sided\n";
    for (std::size_t i = 0; i < T.size(); ++i)
      for (std::size_t k = 0; k < n; ++k) {
        const auto I = static_cast<Eigen::Index>(i), K = static_cast<Eigen::Index>(k);
        t += T[i].c.label() + "," + T[i].metric + "," + s.free[k].name() + "," + g(r.jacobian(I, K)) + "," +
             g(r.sensitivity(I, K)) + "," + g(r.fd_step[k]) + "," + g(r.step_over_noise(I, K)) + "," +
             (r.one_sided[k] ? "1" : "0") + "\n";
      }
    common::write_file_atomic(dir + "/sensitivity.csv", t);
    std::string c = "parameter";
    for (std::size_t k = 0; k < n; ++k) c += "," + s.free[k].name();
    c += "\n";
    for (std::size_t a = 0; a < n; ++a) {
      c += s.free[a].name();
      for (std::size_t b = 0; b < n; ++b)
        c += "," + g(r.uncertainty.correlation(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b)));
      c += "\n";
    }
    common::write_file_atomic(dir + "/correlation.csv", c);
  }
  if (!r.morris.empty()) {
    std::string mo = "output,parameter,mu,mu_star,sigma,mu_star_se\n";
    for (std::size_t o = 0; o < r.morris.size(); ++o)
      for (std::size_t k = 0; k < n; ++k)
        mo += r.morris_outputs[o] + "," + s.free[k].name() + "," + g(r.morris[o].mu[k]) + "," +
              g(r.morris[o].mu_star[k]) + "," + g(r.morris[o].sigma[k]) + "," + g(r.morris[o].mu_star_se[k]) +
              "\n";
    common::write_file_atomic(dir + "/morris.csv", mo);
  }
  if (r.surrogate) {
    // the surrogate's rounds, its view of every metric at its optimum, and the posterior (parameter units)
    std::string rounds = "round,evaluations,expected_improvement,threshold,J_pred,next\n";
    for (std::size_t k = 0; k < r.sur.rounds.size(); ++k) {
      const SurrogateRound& q = r.sur.rounds[k];
      rounds += std::to_string(k + 1) + "," + std::to_string(q.evaluations) + "," + g(q.ei) + "," +
                g(q.threshold) + "," + g(q.J_pred) + "," +
                (q.verify                       ? "verify"
                 : k + 1 == r.sur.rounds.size() ? "stop"
                                                : "infill") +
                "\n";
    }
    common::write_file_atomic(dir + "/surrogate_rounds.csv", rounds);
    std::string sm = "case,metric,target,sigma,noise_sd,sigma_eff,predicted,predicted_sd\n";
    for (std::size_t i = 0; i < T.size() && i < r.sur.y_pred.size(); ++i)
      sm += T[i].c.label() + "," + T[i].metric + "," + g(T[i].value) + "," + g(T[i].sigma) + "," +
            g(r.sur.noise_sd[i]) + "," + g(r.sur.sigma_eff[i]) + "," + g(r.sur.y_pred[i]) + "," +
            g(r.sur.y_sd[i]) + "\n";
    common::write_file_atomic(dir + "/surrogate_metrics.csv", sm);
    // what identifies what: each target's swing across each parameter's range, in its sigma_eff
    if (!r.sur.swing.empty()) {
      // the Morris columns: mu* and sigma of the GP mean's elementary effects over the whole box, per unit
      // of the parameter's range, in the metric's units
      std::string id =
          "case,metric,parameter,swing,sigma_eff,swing_over_sigma,morris_mu_star,morris_sigma,morris_"
          "trajectories\n";
      for (std::size_t i = 0; i < T.size() && i < r.sur.swing.size(); ++i)
        for (std::size_t k = 0; k < n && k < r.sur.swing[i].size(); ++k) {
          const bool mo = i < r.sur.morris.size() && k < r.sur.morris[i].mu_star.size();
          id += T[i].c.label() + "," + T[i].metric + "," + s.free[k].name() + "," + g(r.sur.swing[i][k]) +
                "," + g(r.sur.sigma_eff[i]) + "," + g(r.sur.swing[i][k] / r.sur.sigma_eff[i]) + "," +
                (mo ? g(r.sur.morris[i].mu_star[k]) : "") + "," + (mo ? g(r.sur.morris[i].sigma[k]) : "") +
                "," + (mo ? std::to_string(r.sur.morris[i].trajectories) : "") + "\n";
        }
      common::write_file_atomic(dir + "/surrogate_identification.csv", id);
    }
    std::string post = "name,surrogate_optimum,mean,sd,ci_lo,ci_hi,gauss_newton_std_error\n";
    auto phys = [&](std::size_t k, double u) { return s.free[k].lo + u * (s.free[k].hi - s.free[k].lo); };
    for (std::size_t k = 0; k < n && k < r.sur.post_mean.size(); ++k) {
      const double range = s.free[k].hi - s.free[k].lo;
      const double se = r.uncertainty.std_error.size() > k ? r.uncertainty.std_error[k] : std::nan("");
      post += s.free[k].name() + "," + g(phys(k, r.sur.u_best[k])) + "," + g(phys(k, r.sur.post_mean[k])) +
              "," + g(r.sur.post_sd[k] * range) + "," + g(phys(k, r.sur.ci_lo[k])) + "," +
              g(phys(k, r.sur.ci_hi[k])) + "," + g(se) + "\n";
    }
    common::write_file_atomic(dir + "/posterior.csv", post);
    std::string smp;
    for (std::size_t k = 0; k < n; ++k) smp += (k ? "," : "") + s.free[k].name();
    smp += "\n";
    for (const auto& u : r.sur.samples) {
      for (std::size_t k = 0; k < n; ++k) smp += (k ? "," : "") + g(phys(k, u[k]));
      smp += "\n";
    }
    common::write_file_atomic(dir + "/posterior_samples.csv", smp);
  }
  // every invocation of this calibration (a killed one leaves no row; its finished cases are cached and
  // counted by the rerun as cached): simulations and wall time in all
  std::string runs = "simulations,wall_s,commit\n";
  int sims_total = r.simulations;
  double wall_total = r.wall_s;
  int invocations = 1;
  if (std::filesystem::exists(dir + "/runs.csv")) {
    const common::CsvTable old = common::read_csv(dir + "/runs.csv");
    for (std::size_t k = 0; k < old.rows.size(); ++k) {
      runs += old.cell(k, "simulations") + "," + old.cell(k, "wall_s") + "," + old.cell(k, "commit") + "\n";
      sims_total += static_cast<int>(old.number(k, "simulations"));
      wall_total += old.number(k, "wall_s");
      ++invocations;
    }
  }
  runs += std::to_string(r.simulations) + "," + g(r.wall_s) + "," + dem::ringshear::git_commit() + "\n";
  common::write_file_atomic(dir + "/runs.csv", runs);
  std::string res = "key,value\nJ_start," + g(r.J_start) + "\nJ_best," + g(r.J_best) + "\nbest_eval," +
                    std::to_string(r.best_index) + "\ntermination," + r.termination +
                    "\noptimiser_evaluations," + std::to_string(r.optimiser_evaluations) + "\nrestarts," +
                    std::to_string(r.restarts) + "\nsimulations," + std::to_string(sims_total) + "\nwall_s," +
                    g(wall_total) + "\ninvocations," + std::to_string(invocations) +
                    "\nsimulations_this_run," + std::to_string(r.simulations) + "\nwall_s_this_run," +
                    g(r.wall_s) + "\n";
  auto join = [](const std::vector<std::string>& v) {
    std::string o;
    for (const auto& x : v) o += (o.empty() ? "" : ";") + x;
    return o;
  };
  res += "start_cases," + join(r.start_cases) + "\nbest_cases," + join(r.best_cases) + "\n";
  if (r.truth_index > 0)
    res += "J_truth," + g(r.J_truth) + "\ntruth_eval," + std::to_string(r.truth_index) + "\n";
  if (r.check_index > 0)
    res += "J_check," + g(r.J_check) + "\ncheck_eval," + std::to_string(r.check_index) + "\n";
  if (r.mapped_index > 0)
    res += "J_mapped," + g(r.J_mapped) + "\nmapped_eval," + std::to_string(r.mapped_index) + "\n";
  common::write_file_atomic(dir + "/result.csv", res);
  std::string w;
  for (const auto& x : r.warnings) w += x + "\n";
  common::write_file_atomic(dir + "/warnings.txt", w);
}

}  // namespace calib
