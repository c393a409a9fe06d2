# The ring-shear test: a client of the dem engine (cell, preparation, servo, shear, measurements).
add_library(ringshear STATIC config_toml.cpp cell.cpp measure.cpp specimen.cpp metrics.cpp run_case.cpp)
target_link_libraries(ringshear PUBLIC dem dem_scene PRIVATE ringshear_warnings)
target_compile_definitions(ringshear PRIVATE RINGSHEAR_GIT_COMMIT="${RINGSHEAR_GIT_COMMIT}")
