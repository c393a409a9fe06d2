# Utilities below the engine, used by every layer and knowing nothing of DEM: strict TOML input with
# located errors, the name rule and work limits of every input, atomic whole-file writes, CSV tables, the
# gnuplot runner, string helpers.
add_library(common STATIC toml_input.cpp files.cpp csv.cpp gnuplot.cpp strings.cpp names.cpp work_limits.cpp)
target_include_directories(common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(common PUBLIC tomlplusplus::tomlplusplus Threads::Threads PRIVATE fmt::fmt ringshear_warnings)
