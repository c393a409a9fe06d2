# One Catch2 executable per layer; every TEST_CASE is registered with CTest by name.
include(Catch)

add_library(test_main OBJECT main.cpp)
target_link_libraries(test_main PUBLIC Catch2::Catch2)

file(GLOB DEM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dem/*_test.cpp)
add_executable(dem_tests ${DEM_TEST_SOURCES})
target_link_libraries(dem_tests PRIVATE test_main dem_scene ringshear_warnings)
target_compile_definitions(dem_tests PRIVATE RINGSHEAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
catch_discover_tests(dem_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} PROPERTIES LABELS dem)
