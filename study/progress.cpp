#include "study/progress.hpp"

#include <algorithm>
#include <cmath>

namespace study {

StudyProgress::StudyProgress(std::vector<double> weights) : w_(std::move(weights)), f_(w_.size(), 0.0) {
  double sum = 0;
  int n = 0;
  for (double w : w_)
    if (std::isfinite(w) && w > 0) {
      sum += w;
      ++n;
    }
  const double fill = n > 0 ? sum / n : 1.0;
  for (double& w : w_)
    if (!(std::isfinite(w) && w > 0)) w = fill;
  for (double w : w_) total_ += w;
}

double StudyProgress::done() const {
  double d = 0;
  for (std::size_t i = 0; i < w_.size(); ++i) d += w_[i] * f_[i];
  return d;
}

void StudyProgress::start(double now_s) {
  t0_ = now_s;
  done_at_start_ = done();
}

void StudyProgress::set(std::size_t i, double fraction) {
  if (i < f_.size()) f_[i] = std::clamp(fraction, 0.0, 1.0);
}

double StudyProgress::fraction(std::size_t i) const {
  return i < f_.size() ? f_[i] : 0.0;
}

double StudyProgress::fraction_done() const {
  return total_ > 0 ? done() / total_ : 1.0;
}

double StudyProgress::eta_s(double now_s) const {
  const double d = done(), since = d - done_at_start_, el = now_s - t0_;
  if (!(since > 0) || !(el > 0)) return -1.0;
  return (total_ - d) / (since / el);
}

}  // namespace study
