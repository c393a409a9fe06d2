# Sourced by the smoke-based pipeline tests: seed_cache SRC DEST copies the prepared specimens of SRC (the
# smoke specimen of study_run_smoke, the tests' optional 4th argument) into the test's cache DEST, so that
# the test does not prepare the same specimen again. No SRC, or a missing one: nothing is copied.
seed_cache() { [ -n "${1:-}" ] && [ -d "$1" ] && mkdir -p "$2" && cp "$1"/*.ckpt "$2"/ 2>/dev/null; true; }
