#!/usr/bin/env bash
# Self-check of the step runner: a failing command, also one hidden inside an
# `a && b && c` chain, must stop the script with its status and a report; a
# passing one must not. Runs in throw-away shells, never on the real build.
set -uo pipefail
cd "$(dirname "$0")/.."
fails=0
check() {  # check DESCRIPTION EXPECTED_RC EXPECTED_TEXT SCRIPT
  local what=$1 want_rc=$2 want_text=$3 script=$4 out rc=0
  out=$(bash -c "source .ci/steps.sh; $script" 2>&1) || rc=$?
  if [[ $rc -ne $want_rc ]] || ! grep -qF -- "$want_text" <<<"$out" || grep -q REACHED <<<"$out"; then
    echo "selftest FAILED: $what: exit $rc (want $want_rc), output:" >&2
    printf '%s\n' "$out" | sed 's/^/  | /' >&2
    fails=$((fails + 1))
  else
    echo "selftest ok: $what" >&2
  fi
}
check "a failing command stops the run" 3 "CI FAILED: three (exit 3" \
  'step three bash -c "exit 3"; echo REACHED'
check "a failure in the middle of an && chain stops the run" 1 "CI FAILED: chain (exit 1" \
  'step chain bash -c "true && false && true"; echo REACHED'
check "a failure under set -e inside a chain stops the run" 7 "CI FAILED: set-e (exit 7" \
  'set -e; step set-e bash -c "(exit 7) && true"; echo REACHED'
check "passing steps run on" 0 "ok: two" \
  'step one true; step two true'
check "the README's test command is found" 0 "ctest --test-dir build" \
  'readme_command ctest'
check "the README's viewer command is found" 0 "build/app/viewer/bmd-studio" \
  'readme_command "&& build/app/viewer/bmd-studio"'
check "an ambiguous README pattern is an error" 1 "expected one Quick-start command" \
  'readme_command install-deps.sh'
exit $((fails > 0))
