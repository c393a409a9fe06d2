# Input-file readers and the verification-scene runner. Not part of the engine (which knows no TOML).
add_library(dem_scene STATIC toml_input.cpp scene.cpp names.cpp work_limits.cpp)
target_link_libraries(dem_scene PUBLIC dem tomlplusplus::tomlplusplus PRIVATE ringshear_warnings)
