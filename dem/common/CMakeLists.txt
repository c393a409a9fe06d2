# Utilities below the engine, used by every layer and knowing nothing of DEM: strict TOML input with
# located errors, atomic whole-file writes, CSV tables, the gnuplot runner, string helpers.
add_library(common STATIC toml_input.cpp files.cpp csv.cpp gnuplot.cpp strings.cpp)
target_include_directories(common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(common PUBLIC tomlplusplus::tomlplusplus PRIVATE fmt::fmt ringshear_warnings)
