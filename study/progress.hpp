// The study's progress line: every case's fraction done, weighted by its estimated shear work
// (particles x shear steps, dem/ringshear/plausibility.hpp: a low-rate case has ten times the steps of a
// high-rate one and counts ten times), and the time left from the rate of that work since the shear phase
// began (the preparations before it are another kind of work and would make the rate meaningless).
#pragma once

#include <cstddef>
#include <vector>

namespace study {

class StudyProgress {
 public:
  // One weight per case; a weight that is not finite and positive counts as the mean of the others (1 if
  // none is).
  explicit StudyProgress(std::vector<double> weights);
  // The ETA's clock starts at now_s: work done before it (cached cases) does not count toward the rate.
  void start(double now_s);
  void set(std::size_t case_index, double fraction);  // fraction of that case done, clamped to [0, 1]
  double fraction(std::size_t case_index) const;      // that case's, as last set (0 for an unknown index)
  double fraction_done() const;                       // of the study's work, 0..1
  // Seconds left at now_s at the rate since start(); negative when unknown (nothing done since start).
  double eta_s(double now_s) const;

 private:
  std::vector<double> w_, f_;
  double total_ = 0, t0_ = 0, done_at_start_ = 0;
  double done() const;
};

}  // namespace study
