cmake_minimum_required(VERSION 3.22)
project(ringshear VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(RINGSHEAR_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" ON)
option(RINGSHEAR_SANITIZE "Build with AddressSanitizer and UBSan" OFF)

# Every executable lands in build/<preset>/bin; the release preset builds in build/ so that
# acceptance checks can call build/bin/...
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Results must not depend on the instruction set: no fused multiply-add where the source has a multiply
# and an add (-march levels with FMA would otherwise contract them), so the vectorised contact kernel,
# dispatched to AVX-512, AVX2 or SSE at load time, gives the bits of the scalar one
# (dem/contact_batch.hpp).
add_compile_options(-ffp-contract=off)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Threads REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(Catch2 2 REQUIRED)

add_library(ringshear_warnings INTERFACE)
target_compile_options(ringshear_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                                    -Wno-sign-conversion
                                                    # GCC 12 false positives on std::string concatenation (GCC bug 105329)
                                                    -Wno-restrict)
if(RINGSHEAR_WARNINGS_AS_ERRORS)
  target_compile_options(ringshear_warnings INTERFACE -Werror)
endif()
# AddressSanitizer + UBSan (debug preset). Every target of the project links ringshear_warnings, so the
# sanitizers ride along with it; nothing else is built with them.
add_library(ringshear_sanitizers INTERFACE)
if(RINGSHEAR_SANITIZE)
  target_compile_options(ringshear_sanitizers INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                        -fno-sanitize-recover=undefined)
  target_link_options(ringshear_sanitizers INTERFACE -fsanitize=address,undefined)
endif()
target_link_libraries(ringshear_warnings INTERFACE ringshear_sanitizers)
# The few sources where the tests spend their time (the engine's step, the Gaussian process) are built at
# -O1 under the sanitizers, as AddressSanitizer's documentation advises: unoptimised Eigen under ASan runs
# hundreds of times slower than in the release build (the surrogate recovery test took 166 s instead of
# 0.3 s), and -O1 keeps every check. The rest of the debug build stays at -O0 (fast to compile). -g1 (line
# tables) is enough for the sanitizers' stack traces and compiles faster than full debug information.
if(RINGSHEAR_SANITIZE AND CMAKE_BUILD_TYPE STREQUAL "Debug")
  string(REPLACE "-g" "-g1" CMAKE_CXX_FLAGS_DEBUG "${CMAKE_CXX_FLAGS_DEBUG}")
endif()
function(ringshear_hot_sources)
  if(RINGSHEAR_SANITIZE AND CMAKE_BUILD_TYPE STREQUAL "Debug")
    set_property(SOURCE ${ARGN} APPEND PROPERTY COMPILE_OPTIONS -O1)
  endif()
endfunction()

# Git commit recorded in every output (provenance): regenerated at every build, not only at configure
# time, so results never carry a stale commit (cmake/git_commit.cmake; "-dirty" for local changes).
set(RINGSHEAR_COMMIT_HEADER ${CMAKE_BINARY_DIR}/generated/ringshear_commit.h)
add_custom_target(ringshear_commit
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${RINGSHEAR_COMMIT_HEADER}
          -P ${PROJECT_SOURCE_DIR}/cmake/git_commit.cmake
  BYPRODUCTS ${RINGSHEAR_COMMIT_HEADER}
  COMMENT "recording the git commit")

add_subdirectory(dem)
add_subdirectory(study)
add_subdirectory(calibration)

enable_testing()
add_subdirectory(tests)
