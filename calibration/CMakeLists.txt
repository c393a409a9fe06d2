# The calibrator (issue #5): so far the NLopt wrapper.
find_package(NLopt REQUIRED)
add_library(calibration STATIC optimizer.cpp)
target_include_directories(calibration PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(calibration PUBLIC NLopt::nlopt PRIVATE ringshear_warnings)
