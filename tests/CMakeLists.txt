# Tests: one Catch2 executable per test file (tests/<layer>/<topic>_test.cpp -> <layer>_<topic>_test),
# so that each area builds and runs on its own; every TEST_CASE is registered with CTest by name and
# labelled with its layer.
include(Catch)

add_library(test_main OBJECT main.cpp)
target_link_libraries(test_main PUBLIC Catch2::Catch2 PRIVATE ringshear_sanitizers)

# Tests that run whole ring-shear cases are labelled <layer>-pipeline (one label: catch_discover_tests
# would split a list): `ctest -L ringshear` still selects them, `-LE pipeline` leaves them out (minutes
# each in the sanitizer build, where .ci/run does so).
set(ringshear_pipeline_tests ringshear_smoke_test ringshear_threads_test ringshear_sector_test)

function(ringshear_add_tests layer)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*_test.cpp)
  foreach(src ${sources})
    get_filename_component(name ${src} NAME_WE)
    set(target ${layer}_${name})
    set(label ${layer})
    if(target IN_LIST ringshear_pipeline_tests)
      set(label ${layer}-pipeline)
    endif()
    add_executable(${target} ${src})
    target_link_libraries(${target} PRIVATE test_main ${ARGN} ringshear_warnings)
    target_compile_definitions(${target} PRIVATE RINGSHEAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    # ctest runs two tests at a time on 2 cores: one OpenMP thread each (tests that need more
    # threads, e.g. the determinism test, set them explicitly)
    # -w NoTests: a run whose test name matches nothing fails instead of passing with 0 assertions
    catch_discover_tests(${target} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} EXTRA_ARGS -w NoTests
                         PROPERTIES LABELS ${label} ENVIRONMENT OMP_NUM_THREADS=1)
  endforeach()
endfunction()

ringshear_add_tests(dem dem_scene)
ringshear_add_tests(ringshear ringshear)

# The user's command on the smoke case, and a real kill -9 / resume of it. The smoke specimen that
# study_run_smoke prepares (${smoke_specimens}) is copied into the caches of the other smoke-based
# pipeline tests (fixture smoke_run), so it is prepared once per ctest run instead of five times (its
# preparation is three quarters of a smoke case's cost).
set(smoke_specimens ${CMAKE_BINARY_DIR}/test-runs/specimens)
add_test(NAME study_run_smoke COMMAND study_cli run sweeps/smoke.toml --out ${CMAKE_BINARY_DIR}/test-runs --quiet
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
add_test(NAME study_kill_and_resume_smoke
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ringshear/kill_resume.sh $<TARGET_FILE:study_cli>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-kill-resume ${smoke_specimens})
set_tests_properties(study_run_smoke study_kill_and_resume_smoke PROPERTIES LABELS ringshear-pipeline
                     ENVIRONMENT OMP_NUM_THREADS=1)
set_tests_properties(study_kill_and_resume_smoke PROPERTIES FIXTURES_REQUIRED smoke_run)
# The smoke fingerprint: the smoke case's result files against tests/ringshear/fingerprint.csv and its
# results version, and reports/quick.md of this code's results version (dem/ringshear/provenance.hpp).
# (from an empty directory: a smoke case left by an older build would otherwise be reused unchecked)
add_test(NAME study_run_smoke_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${CMAKE_BINARY_DIR}/test-runs)
set_tests_properties(study_run_smoke_clean PROPERTIES FIXTURES_SETUP smoke_clean LABELS ringshear-pipeline)
set_tests_properties(study_run_smoke PROPERTIES FIXTURES_SETUP smoke_run FIXTURES_REQUIRED smoke_clean)
add_test(NAME ringshear_smoke_fingerprint
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ringshear/fingerprint.sh check
                 ${CMAKE_BINARY_DIR}/test-runs/smoke/HR-200-RF ${PROJECT_SOURCE_DIR})
set_tests_properties(ringshear_smoke_fingerprint PROPERTIES LABELS ringshear-pipeline FIXTURES_REQUIRED smoke_run)
ringshear_add_tests(study study_lib study_runner)
add_test(NAME study_driver_smoke_sweep
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/study/study_cli.sh $<TARGET_FILE:study_cli> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/test-study ${smoke_specimens})
set_tests_properties(study_driver_smoke_sweep PROPERTIES LABELS study-pipeline ENVIRONMENT OMP_NUM_THREADS=1
                     FIXTURES_REQUIRED smoke_run)
# study bench and study export-liggghts on the smoke case (fields parse and are positive; not a timing test)
add_test(NAME study_bench_smoke
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/study/bench_cli.sh $<TARGET_FILE:study_cli> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/test-bench ${smoke_specimens})
set_tests_properties(study_bench_smoke PROPERTIES LABELS study-pipeline ENVIRONMENT OMP_NUM_THREADS=1
                     FIXTURES_REQUIRED smoke_run)
ringshear_add_tests(calibration calibrator)
# Synthetic recovery at smoke scale (tests/calibration/recovery.sh): targets at known friction, calibration
# from a distant start, kill -9 and rerun, sensitivity, Morris, report, MPI, and the recovery across
# packings; about 13 minutes on 2 cores, the longest test, alone on both cores (RUN_SERIAL). Run on one
# core each, as two tests side by side (the script's parts same-packing and across-packings), it took
# longer: the across-packings part alone exceeded 15 minutes on one core.
add_test(NAME calibration_synthetic_recovery
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/calibration/recovery.sh $<TARGET_FILE:study_cli>
                 $<TARGET_FILE:calibrate_cli> ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-recovery all)
set_tests_properties(calibration_synthetic_recovery PROPERTIES LABELS calibration-pipeline RUN_SERIAL TRUE
                     TIMEOUT 2400)


# Hardening (issue 14): the bad-input corpus (every input refused before anything runs, with its
# message), unit tests of the validators, and fault tests (corrupt results and checkpoints, a full disk).
ringshear_add_tests(hardening study_runner study_lib)
add_test(NAME hardening_bad_input_corpus
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hardening/corpus.sh $<TARGET_FILE:study_cli>
                 $<TARGET_FILE:calibrate_cli> $<TARGET_FILE:dem_cli> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/test-corpus)
set_tests_properties(hardening_bad_input_corpus PROPERTIES LABELS hardening ENVIRONMENT OMP_NUM_THREADS=1)
# Fault tests on one reference run (a fixture: one preparation, two short shears, ~35 s): corrupt
# results and checkpoints, a second process, an unwritable cache, a calibration that fails throughout;
# and a full disk on a tmpfs (root only: "Skipped" otherwise, with the reason).
add_test(NAME hardening_reference_run
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hardening/reference.sh $<TARGET_FILE:study_cli> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/test-hardening ${smoke_specimens})
add_test(NAME hardening_faults
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hardening/faults.sh $<TARGET_FILE:study_cli>
                 $<TARGET_FILE:calibrate_cli> ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-hardening)
add_test(NAME hardening_disk_full
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hardening/disk_full.sh $<TARGET_FILE:study_cli> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/test-hardening)
set_tests_properties(hardening_reference_run PROPERTIES FIXTURES_SETUP hardening_ref FIXTURES_REQUIRED smoke_run)
set_tests_properties(hardening_faults hardening_disk_full PROPERTIES FIXTURES_REQUIRED hardening_ref)
set_tests_properties(hardening_disk_full PROPERTIES SKIP_RETURN_CODE 77)
set_tests_properties(hardening_reference_run hardening_faults hardening_disk_full PROPERTIES LABELS hardening-pipeline
                     ENVIRONMENT OMP_NUM_THREADS=1)

# Each layer includes only the layers it links (tests/layering.sh).
add_test(NAME layering COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layering.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(layering PROPERTIES LABELS build)
