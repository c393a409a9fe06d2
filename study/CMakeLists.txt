add_executable(study_cli study_main.cpp)
set_target_properties(study_cli PROPERTIES OUTPUT_NAME study)
target_link_libraries(study_cli PRIVATE ringshear CLI11::CLI11 ringshear_warnings)
