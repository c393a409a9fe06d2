#pragma once

#include <array>
#include <string>
#include <string_view>
#include <utility>

#include "dem/common/enum_names.hpp"

namespace calib {

// Why an evaluation was asked for (evaluations.csv's purpose column and the report's counts, in this
// order): the optimiser's start and steps, the surrogate's design, infill and confirmation, the replicate
// packings for the noise, the central differences, the Morris screening, a synthetic recovery's
// evaluation at the known answer, and the best point simulated again under the check settings
// (Settings::check_set, e.g. the full ring after a search in a sector), and, with the space mapping
// (Settings::check_correct), the mapped optimum simulated under those settings.
enum class Purpose {
  start,
  optimise,
  design,
  infill,
  confirm,
  noise,
  jacobian,
  morris,
  truth,
  check,
  mapped
};
inline constexpr std::array<std::pair<std::string_view, Purpose>, 11> kPurposeNames{{
    {"start", Purpose::start},
    {"optimise", Purpose::optimise},
    {"design", Purpose::design},
    {"infill", Purpose::infill},
    {"confirm", Purpose::confirm},
    {"noise", Purpose::noise},
    {"jacobian", Purpose::jacobian},
    {"morris", Purpose::morris},
    {"truth", Purpose::truth},
    {"check", Purpose::check},
    {"mapped", Purpose::mapped},
}};
inline std::string to_string(Purpose p) {
  return std::string(common::name_of(kPurposeNames, p));
}
// asked for by the optimiser or the surrogate (start, optimise, design, infill, confirm): its history
inline bool is_optimiser(Purpose p) {
  return p == Purpose::start || p == Purpose::optimise || p == Purpose::design || p == Purpose::infill ||
         p == Purpose::confirm;
}

}  // namespace calib
