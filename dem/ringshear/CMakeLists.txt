# The ring-shear test: a client of the dem engine (cell, preparation, servo, shear, measurements).
add_library(ringshear STATIC plausibility.cpp cache_file.cpp case_record.cpp config_toml.cpp config_keys.cpp config_checks.cpp cell.cpp
                             measure.cpp specimen.cpp metrics.cpp run_case.cpp provenance.cpp paper_label.cpp)
target_sources(ringshear PRIVATE shear.cpp export_liggghts.cpp)  # shear loop (study run, study bench); LIGGGHTS export
target_link_libraries(ringshear PUBLIC dem common PRIVATE ringshear_warnings)
add_dependencies(ringshear ringshear_commit)
set_source_files_properties(provenance.cpp PROPERTIES OBJECT_DEPENDS ${RINGSHEAR_COMMIT_HEADER})
target_include_directories(ringshear PRIVATE ${CMAKE_BINARY_DIR}/generated)
