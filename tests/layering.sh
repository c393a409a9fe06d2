#!/usr/bin/env bash
# Each layer includes only the layers it links (every target shares the one include root, the project
# directory, so the compiler alone would not stop an upward include). Layers, bottom up, as linked in
# the CMakeLists: common; the engine (dem/*.hpp); dem_scene and ringshear on the engine; the dem tool;
# study on ringshear; the calibration math (optimizer, morris, sensitivity, gp, surrogate, halton: nothing of ours); the
# calibrator on study. Fails listing every include that reaches a layer not linked.
set -u
root=${1:-.}
cd "$root" || exit 2
fail=0
check() {  # check "<files>" "<allowed include regex>"
  local files=$1 allowed=$2 f inc
  for f in $files; do
    while IFS= read -r inc; do
      if ! [[ $inc =~ $allowed ]]; then
        echo "layering: $f includes \"$inc\""
        fail=1
      fi
    done < <(sed -n 's/^#include "\([^"]*\)".*/\1/p' "$f")
  done
}
engine='^dem/[a-z_]+\.hpp$'
common='^dem/common/[a-z_]+\.hpp$'
check "$(ls dem/common/*.cpp dem/common/*.hpp)" "$common"
check "$(ls dem/*.cpp dem/*.hpp)" "$engine|$common"
check "$(ls dem/scene/*.cpp dem/scene/*.hpp)" "$engine|$common|^dem/scene/"
check "$(ls dem/ringshear/*.cpp dem/ringshear/*.hpp)" "$engine|$common|^dem/ringshear/|^ringshear_commit\.h$"
check "$(ls dem/tools/*.cpp dem/tools/*.hpp)" "$engine|$common|^dem/scene/|^dem/tools/"
# the commands' main files also share the header-only CLI11 range checks of dem/tools/cli_checks.hpp
cli='^dem/tools/cli_checks\.hpp$'
check "$(ls study/*.cpp study/*.hpp | grep -v '_main\.cpp$')" "$engine|$common|^dem/ringshear/|^study/"
check "study/study_main.cpp" "$engine|$common|^dem/ringshear/|^study/|$cli"
math='^calibration/(optimizer|morris|sensitivity|halton|gp|surrogate)\.hpp$'
check "$(ls calibration/{optimizer,morris,sensitivity,gp,surrogate}.{cpp,hpp} calibration/halton.hpp)" "$math"
check "$(ls calibration/*.cpp calibration/*.hpp | grep -v '_main\.cpp$')" "$engine|$common|^dem/ringshear/|^study/|^calibration/"
check "calibration/calibrate_main.cpp" "$engine|$common|^dem/ringshear/|^study/|^calibration/|$cli"
# the engine's own headers name no client layer, and the two checks above can fail:
if [[ "dem/ringshear/config.hpp" =~ $engine ]] || ! [[ "dem/world.hpp" =~ $engine ]]; then
  echo "layering: the engine pattern is wrong"
  fail=1
fi
[ $fail -eq 0 ] && echo "layering: every include stays within the linked layers"
exit $fail
