#!/usr/bin/env bash
# binpick-demo exits 0 only when the world's bin is empty, whatever the robot
# was told: a robot that stops after one pick leaves boxes behind (exit 1); a
# single box picked empties the bin (exit 0). Without --work-dir the demo works
# in a temporary folder: removed after an emptied bin, kept (and named) after
# one left with boxes. Usage: demo_exit_status.sh BIN_DIR
set -uo pipefail
bin=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; cat "$work/out" "$work/err"; exit 1; }
# run NAME EXPECTED_STATUS ARGS...: one demo; checks its exit status against the world's boxes_left.
run() {
  local name=$1 want=$2
  shift 2
  local temp="$work/tmp-$name"
  mkdir -p "$temp"
  TMPDIR="$temp" "$bin/binpick-demo" --time-scale 0 --timeout 300 "$@" >"$work/out" 2>"$work/err"
  local status=$?
  local kept
  kept=$(find "$temp" -mindepth 1 -maxdepth 1 -name 'binpick-demo-*')
  if [ "$status" -eq 0 ]; then
    [ -z "$kept" ] || fail "$name: exit 0 but the temporary folder $kept is left"
  else
    [ -f "$kept/binpickd.log" ] || fail "$name: exit $status but no kept folder with the daemon log in $temp"
    grep -qF "kept in $kept" "$work/err" || fail "$name: the kept folder $kept is not named on stderr"
  fi
  local summary
  summary=$(grep '^SUMMARY ' "$work/out" | cut -c9-) || fail "$name: no SUMMARY line"
  local left
  left=$(jq '.boxes_left' <<<"$summary")
  [ "$status" -eq "$want" ] || fail "$name: exit status $status, expected $want ($summary)"
  if [ "$want" -eq 0 ]; then [ "$left" -eq 0 ] || fail "$name: exit 0 with $left boxes left"; fi
  if [ "$want" -eq 1 ]; then [ "$left" -gt 0 ] || fail "$name: exit 1 with the bin empty"; fi
  echo "$name: exit $status, boxes_left $left, robot stopped on $(jq -r '.robot_stop_reason' <<<"$summary")"
}
run stopped_early 1 --boxes 3 --seed 21 --robot-arg=--max-picks=1
run single_box 0 --boxes 1 --seed 21 --arrangement single
