# Below the engine: TOML input, atomic files, CSV, gnuplot, strings (library `common`).
add_subdirectory(common)

# The engine. Optimisation flags (-O3 -march=x86-64-v2) come from the release preset, not from here.
add_library(dem STATIC
  particles.cpp contact_params.cpp contact_batch.cpp leapfrog.cpp walls.cpp world.cpp periodic.cpp diagnostics.cpp averaging.cpp checkpoint.cpp servo.cpp thread_governor.cpp vtk.cpp)
# sqrt without errno and no FP traps assumed, so that the batched kernel and the leapfrog update
# vectorise: their sqrt and selects (the values are the same; neither flag allows reassociation)
set_source_files_properties(contact_batch.cpp leapfrog.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
ringshear_hot_sources(contact_batch.cpp leapfrog.cpp walls.cpp world.cpp periodic.cpp averaging.cpp)
target_include_directories(dem PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dem PUBLIC common Eigen3::Eigen OpenMP::OpenMP_CXX PRIVATE ringshear_warnings)

add_subdirectory(scene)
add_subdirectory(tools)
add_subdirectory(ringshear)
