// The Markdown report of a study directory (written by `study run SWEEP.toml`, see report_data.hpp):
// figures (Fig. 3 and Fig. 4 analogues of the paper, torque-based tau, velocity profiles) as SVG drawn
// by gnuplot in a folder beside the report (reports/<study>.md -> reports/<study>/*.svg, linked by
// relative paths), tables of metrics, inertial numbers and sigma_n bands, the paper-trend checks
// (trends.hpp) and provenance. Reads only the study directory; the report and each figure are written
// atomically. Without gnuplot the report is still written, with a warning line in place of each figure.
#pragma once

#include <string>
#include <vector>

namespace study {

struct ReportOptions {
  bool figures = true;  // false: no gnuplot, as if it were not installed (also: RINGSHEAR_NO_GNUPLOT=1)
  // a study directory of replicates whose seed-to-seed noise stands for this study's when every case
  // here has one seed (trends.hpp NoiseSource); empty: none
  std::string noise_from;
};

// Writes the report to `report_path` and its figures to <dir of report>/<stem of report>/. Problems
// that do not stop the report (missing files, figures not drawn) are appended to *warnings, one per
// line (warnings may be null); they are also listed at the end of the report. Throws
// std::runtime_error when the study directory cannot be read at all.
void write_study_report(const std::string& study_dir, const std::string& report_path, std::string* warnings);
void write_study_report(const std::string& study_dir, const std::string& report_path,
                        const ReportOptions& options, std::string* warnings);

// The report's section headings ("## 1. Study", ...), in order.
const std::vector<std::string>& report_section_headings();

}  // namespace study
