# The verification-scene runner (TOML scenes through common/toml_input). Not part of the engine (which
# knows no TOML).
add_library(dem_scene STATIC scene.cpp)
target_link_libraries(dem_scene PUBLIC dem common PRIVATE ringshear_warnings)
