add_executable(dem_cli dem_main.cpp bench.cpp)
set_target_properties(dem_cli PROPERTIES OUTPUT_NAME dem)
target_link_libraries(dem_cli PRIVATE dem_scene CLI11::CLI11 ringshear_warnings)
