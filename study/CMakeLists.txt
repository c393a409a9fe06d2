add_executable(study_cli study_main.cpp)
set_target_properties(study_cli PROPERTIES OUTPUT_NAME study)
target_link_libraries(study_cli PRIVATE ringshear CLI11::CLI11 ringshear_warnings)

# summary.csv, the study table: written by the runner, read by the report and the calibrator's targets
add_library(study_summary STATIC summary.cpp)
target_include_directories(study_summary PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(study_summary PUBLIC ringshear common PRIVATE ringshear_warnings)

# The study report (Markdown + gnuplot SVG figures) from a study directory.

add_library(study_lib STATIC report_data.cpp trends.cpp plots.cpp report_figures.cpp
                             report_tables.cpp report_sector.cpp report_variants.cpp report.cpp)
target_include_directories(study_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(study_lib PUBLIC study_summary common dem ringshear fmt::fmt PRIVATE tomlplusplus::tomlplusplus ringshear_warnings)

# Sweep plans and the case runner (threads; MPI when found at configure time).
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  add_library(study_runner STATIC sweep.cpp runner.cpp mpi_runner.cpp housekeeping.cpp case_state.cpp progress.cpp)
  target_link_libraries(study_runner PUBLIC MPI::MPI_CXX)
  target_compile_definitions(study_runner PUBLIC RINGSHEAR_HAVE_MPI=1)
else()
  message(STATUS "MPI not found: study runs cases with threads only")
  add_library(study_runner STATIC sweep.cpp runner.cpp mpi_stub.cpp housekeeping.cpp case_state.cpp progress.cpp)
endif()
target_include_directories(study_runner PUBLIC ${PROJECT_SOURCE_DIR})
target_sources(study_runner PRIVATE bench.cpp)  # study bench, study export-liggghts
target_link_libraries(study_runner PUBLIC study_summary ringshear PRIVATE ringshear_warnings)
target_link_libraries(study_cli PRIVATE study_runner study_lib)
