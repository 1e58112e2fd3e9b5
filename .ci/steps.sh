# Step runner for .ci/run and the fresh-machine check; source it from bash.
#
#   step NAME COMMAND [ARGS...]
# runs COMMAND, prints its wall time and status, and on a non-zero status
# prints "CI FAILED: NAME (exit N)" and exits the calling script with N.
# The status is checked explicitly, so it holds whatever the command is: a
# `bash -c "a && b && c"` chain fails when any link fails, which `set -e`
# alone would not catch inside the chain.
#
#   step_summary
# prints every passed step's wall time (a table for the CI log).
#
#   readme_command PATTERN
# prints the one Quick-start command of README.md that contains PATTERN
# (fails when there is not exactly one), so CI runs what a reader runs.

step() {
  local name=$1
  shift
  local t0=$SECONDS rc=0
  echo "=== step: $name" >&2
  "$@" || rc=$?
  if [[ $rc -ne 0 ]]; then
    echo "=== CI FAILED: $name (exit $rc, $((SECONDS - t0)) s)" >&2
    exit "$rc"
  fi
  echo "=== ok: $name ($((SECONDS - t0)) s)" >&2
  STEP_TIMES+=("$(printf '%5d s  %s' $((SECONDS - t0)) "$name")")
}

STEP_TIMES=()
step_summary() {
  echo "=== wall time per step" >&2
  printf '%s\n' "${STEP_TIMES[@]}" >&2
}

readme_command() {
  local pattern=$1 readme=${2:-README.md}
  local lines
  # The first fenced block after the "## Quick start" heading.
  lines=$(awk '/^## Quick start/ {q = 1; next}
               q && /^```/ {if (inb) exit; inb = 1; next}
               inb {print}' "$readme" | grep -F -- "$pattern")
  if [[ -z "$lines" || $(printf '%s\n' "$lines" | wc -l) -ne 1 ]]; then
    echo "readme_command: expected one Quick-start command containing '$pattern' in $readme" >&2
    return 1
  fi
  printf '%s\n' "$lines"
}
