// Internal to the report: the sections, each returning its Markdown text (report.cpp assembles them).
#pragma once

#include <string>
#include <vector>

#include "study/plots.hpp"
#include "study/report_data.hpp"
#include "study/trends.hpp"

namespace study::detail {

struct Context {
  const StudyData& study;
  const Plotter& plotter;
  std::vector<std::string>& warnings;
};

std::string section_fig3(const Context& c);      // 2: q and eps_v against gamma per sigma_n
std::string section_fig4(const Context& c);      // 3: CN and porosity against gamma per sigma_n
std::string section_tau(const Context& c);       // 4: torque-based tau beside q
std::string section_profiles(const Context& c);  // 5: v_theta / v_wall against z/h
std::string section_metrics(const StudyData& s, const NoiseSource& noise = {});  // 6
std::string section_inertial(const StudyData& s);                                // 7
std::string section_trends(const StudyData& s, const NoiseSource& noise = {});   // 8
std::string section_provenance(const StudyData& s);                              // 9
bool has_sector_axis(const StudyData& s);                                        // a cell.sector_deg axis
std::string section_sector(const StudyData& s);  // 10 (only with a sector axis)
bool has_variant_axis(const StudyData& s);       // [[sweep.variant]]s: a "variant" axis
StudyData base_cases(const StudyData& s);        // the cases of variant "base" (all without variants)
// 10 or 11 (only with variants): the controlled experiments against the base cases
std::string section_variants(const Context& c, const NoiseSource& noise, const std::string& heading);

// Markdown helpers.
std::string md_cell(const std::string& s);  // '|' escaped, newlines flattened
std::string md_row(const std::vector<std::string>& cells);
std::string md_header(const std::vector<std::string>& cells);
std::string file_safe(const std::string& s);  // [A-Za-z0-9._-], others '_'
std::string stress_label(double kPa);         // "200 kPa"

}  // namespace study::detail
