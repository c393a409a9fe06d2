// Built when MPI was not found at configure time: everything runs in this process.
#include "study/runner.hpp"

namespace study {
bool mpi_available() {
  return false;
}
StudyOutcome run_study_mpi(const Plan& plan, const RunOptions& opt) {
  return run_study(plan, opt);
}
}  // namespace study
