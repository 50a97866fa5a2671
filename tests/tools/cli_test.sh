#!/usr/bin/env bash
# The hurdle tool's exit codes and messages, as a user or a script sees them:
#   cli_test.sh HURDLE_BINARY CASE
# 0 done, 1 bad input (a message "hurdle: ..." naming it), 2 the walk stopped, 3 the walk touched
# the true geometry.
set -uo pipefail
hurdle="${1:?usage: cli_test.sh HURDLE_BINARY CASE}"
case_name="${2:?usage: cli_test.sh HURDLE_BINARY CASE}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# expect CODE PATTERN -- COMMAND...: the exit code, and PATTERN (grep -E) in stdout + stderr.
expect() {
  local code="$1" pattern="$2"
  shift 3
  "$@" > "$work/out.txt" 2>&1
  local got=$?
  if [ "$got" -ne "$code" ]; then
    echo "FAIL: '$*' exited $got, expected $code; it printed:"
    tail -n 20 "$work/out.txt"
    exit 1
  fi
  if ! grep -Eq -- "$pattern" "$work/out.txt"; then
    echo "FAIL: '$*' did not print /$pattern/; it printed:"
    tail -n 20 "$work/out.txt"
    exit 1
  fi
  echo "ok: '$*' exited $got and printed /$pattern/"
}

case "$case_name" in
  walk)
    expect 0 "obstacle 1: overcome \(left around, right over\).*" -- "$hurdle" walk --scene exp1
    # Without avoidance the leg sweeps through the box: a contact is a failure.
    expect 3 "cycles in contact" -- "$hurdle" walk --scene exp1 --avoidance none
    ;;
  bad-input)
    expect 1 "^hurdle: .*nosuch\.json" -- "$hurdle" walk --scene "$work/nosuch.json"
    printf '{"obstacles": [{"id": 1, "shape": "box"' > "$work/cut.json"
    expect 1 "^hurdle: .*cut\.json" -- "$hurdle" walk --scene "$work/cut.json"
    mkdir -p "$work/empty"
    expect 1 "^hurdle: " -- "$hurdle" perceive "$work/empty"
    expect 1 "^hurdle: " -- "$hurdle" run --scene "$work/nosuch.json" --out "$work/run"
    # A malformed option: CLI11's message and its code for a failed check (105).
    expect 105 "avoidance: sideways not in" -- "$hurdle" walk --avoidance sideways
    ;;
  synth-eval)
    # hurdle eval's scenes by seed: 44 has a rock made in memory, written into scene.json,
    # which perceive reads back with the dataset.
    expect 0 "wrote 2 frames of scene 'eval:44' \(2 obstacles" -- \
      "$hurdle" synth --scene eval:44 --frames 2 --out "$work/eval44"
    grep -q '"triangles"' "$work/eval44/scene.json" || { echo "FAIL: no inline mesh"; exit 1; }
    expect 0 "environment: " -- "$hurdle" perceive "$work/eval44"
    expect 0 "environment: " -- "$hurdle" perceive "$work/eval44" --refine-floor
    expect 1 "^hurdle: scene 'eval:x': expected eval:SEED" -- \
      "$hurdle" synth --scene eval:x --out "$work/bad"
    ;;
  *)
    echo "cli_test.sh: unknown case '$case_name'"
    exit 2
    ;;
esac
