# The calibrator (issue #5).
# `calibration`: the math, knowing nothing of DEM (NLopt wrapper, Morris screening, local sensitivity and
# Gauss-Newton uncertainty).
find_package(NLopt REQUIRED)
add_library(calibration STATIC optimizer.cpp morris.cpp sensitivity.cpp gp.cpp surrogate.cpp)
ringshear_hot_sources(gp.cpp surrogate.cpp)
target_include_directories(calibration PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(calibration PUBLIC NLopt::nlopt Eigen3::Eigen PRIVATE ringshear_warnings)

# `calibrator`: targets, settings, the DEM objective through the study runner, the procedure, the report.
add_library(calibrator STATIC targets.cpp setup.cpp evaluations.cpp objective.cpp calibrate.cpp make_targets.cpp report.cpp compare.cpp
                              report_figures.cpp report_tables.cpp)
target_include_directories(calibrator PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(calibrator PUBLIC calibration study_runner study_lib ringshear
                      PRIVATE tomlplusplus::tomlplusplus ringshear_warnings)

add_executable(calibrate_cli calibrate_main.cpp)
set_target_properties(calibrate_cli PROPERTIES OUTPUT_NAME calibrate)
target_link_libraries(calibrate_cli PRIVATE calibrator CLI11::CLI11 ringshear_warnings)

# fast-cpp-csv-parser's error classes strncpy the file name into a fixed buffer; GCC flags the inlined
# copy (-Wstringop-truncation) in the file that reads the targets. Not our code: silenced for that file only.
set_source_files_properties(targets.cpp PROPERTIES COMPILE_OPTIONS -Wno-stringop-truncation)
