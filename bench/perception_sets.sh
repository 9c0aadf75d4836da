#!/usr/bin/env bash
# The simulated evaluation sets of docs/perception.md, rendered with binpick-sim
# and judged with binpick-evaluate (pooled over each set's seeds). Recordings
# are rendered once into OUT and reused, so two builds can be compared on the
# same frames:
#
#   bench/perception_sets.sh [--bin DIR] [--config FILE] [--profile P] OUT [SET...]
#
# SET is any of the names below (default: all). Prints one summary line and one
# error line per set; --per-frame output of each set is kept in OUT/<set>.txt.
set -euo pipefail

bin=build/bin
config=()
profile=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --bin) bin=$2; shift 2 ;;
    --config) config=(--config "$2"); shift 2 ;;
    --profile) profile=(--profile "$2"); shift 2 ;;
    -h|--help) sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "perception_sets.sh: unknown flag $1" >&2; exit 2 ;;
    *) break ;;
  esac
done
if [[ $# -lt 1 ]]; then
  echo "perception_sets.sh: no OUT folder given (--help)" >&2
  exit 2
fi
out=$1; shift

# name: binpick-sim flags; first seed; last seed. Seeds 301-316 were held out
# until the eleventh session and have been tuned on since; 501 and up were
# first rendered in the twelfth session to check the changes made on them, and
# tuned on later in it; 601 and up checked those, 701 and up the last of them;
# 801 and up were first rendered in the thirteenth session, to check its changes,
# and tuned on in the fourteenth; 901 and up checked the fourteenth's changes;
# 1001 and up were rendered at its end, to measure them once more; 1101 and up were
# rendered in the fifteenth session to check its seam rule; 1201 and up in the
# sixteenth, to set its print-cut threshold unseen; 1301 and up at the start of
# the seventeenth, to measure the code as it stood on scenes it was not tuned on
# (then tuned on); 1401 and up later in it, to measure its changes unseen; 1501
# and up at the end of the nineteenth, to measure its changes unseen.
declare -A flags=(
  [cluttered]="--scene cluttered --frames 2"
  [adjacent]="--scene adjacent --frames 2"
  [adjacent-avg4]="--scene adjacent --frames 2 --depth-frames 4"
  [heldout-cluttered]="--scene cluttered --frames 1"
  [heldout-adjacent]="--scene adjacent --frames 1"
  [heldout-stacked]="--scene stacked --frames 1"
  [tilted]="--scene tilted --frames 1"
  [noise-1.5]="--scene cluttered --frames 1 --tof-noise 1.5"
  [noise-2]="--scene cluttered --frames 1 --tof-noise 2"
  [fresh-cluttered]="--scene cluttered --frames 1"
  [fresh-adjacent]="--scene adjacent --frames 1"
  [fresh2-cluttered]="--scene cluttered --frames 1"
  [fresh3-cluttered]="--scene cluttered --frames 1"
  [fresh4-cluttered]="--scene cluttered --frames 1"
  [fresh4-adjacent]="--scene adjacent --frames 1"
  [fresh5-cluttered]="--scene cluttered --frames 1"
  [fresh5-adjacent]="--scene adjacent --frames 1"
  [fresh6-cluttered]="--scene cluttered --frames 1"
  [fresh6-adjacent]="--scene adjacent --frames 1"
  [fresh7-cluttered]="--scene cluttered --frames 1"
  [fresh7-adjacent]="--scene adjacent --frames 1"
  [fresh8-cluttered]="--scene cluttered --frames 1"
  [fresh8-adjacent]="--scene adjacent --frames 1"
  [fresh9-cluttered]="--scene cluttered --frames 1"
  [fresh9-adjacent]="--scene adjacent --frames 1"
  [fresh10-cluttered]="--scene cluttered --frames 1"
  [fresh10-adjacent]="--scene adjacent --frames 1"
  [fresh11-cluttered]="--scene cluttered --frames 1"
  [fresh11-adjacent]="--scene adjacent --frames 1"
  [fresh12-cluttered]="--scene cluttered --frames 1"
  [fresh12-adjacent]="--scene adjacent --frames 1"
)
declare -A seeds=(
  [cluttered]="11 13" [adjacent]="11 21" [adjacent-avg4]="11 21"
  [heldout-cluttered]="301 316" [heldout-adjacent]="301 306" [heldout-stacked]="301 306"
  [tilted]="401 424" [noise-1.5]="301 316" [noise-2]="301 316"
  [fresh-cluttered]="501 532" [fresh-adjacent]="501 516" [fresh2-cluttered]="601 632" [fresh3-cluttered]="701 732"
  [fresh4-cluttered]="801 832" [fresh4-adjacent]="801 816"
  [fresh5-cluttered]="901 932" [fresh5-adjacent]="901 916"
  [fresh6-cluttered]="1001 1032" [fresh6-adjacent]="1001 1016"
  [fresh7-cluttered]="1101 1132" [fresh7-adjacent]="1101 1116"
  [fresh8-cluttered]="1201 1232" [fresh8-adjacent]="1201 1216"
  [fresh9-cluttered]="1301 1332" [fresh9-adjacent]="1301 1316"
  [fresh10-cluttered]="1401 1432" [fresh10-adjacent]="1401 1416"
  [fresh11-cluttered]="1501 1532" [fresh11-adjacent]="1501 1516"
  [fresh12-cluttered]="1601 1632" [fresh12-adjacent]="1601 1616"
)
order=(cluttered adjacent adjacent-avg4 heldout-cluttered heldout-adjacent heldout-stacked tilted noise-1.5 noise-2
  fresh-cluttered fresh-adjacent fresh2-cluttered fresh3-cluttered fresh4-cluttered fresh4-adjacent
  fresh5-cluttered fresh5-adjacent fresh6-cluttered fresh6-adjacent fresh7-cluttered fresh7-adjacent
  fresh8-cluttered fresh8-adjacent fresh9-cluttered fresh9-adjacent
  fresh10-cluttered fresh10-adjacent fresh11-cluttered fresh11-adjacent fresh12-cluttered fresh12-adjacent)
sets=("$@")
[[ ${#sets[@]} -eq 0 ]] && sets=("${order[@]}")
for set in "${sets[@]}"; do
  [[ -n "${flags[$set]:-}" ]] || { echo "perception_sets.sh: no set named $set (one of: ${order[*]})" >&2; exit 2; }
done
for tool in binpick-sim binpick-evaluate; do
  [[ -x "$bin/$tool" ]] || { echo "perception_sets.sh: $bin/$tool not found (--bin DIR)" >&2; exit 2; }
done

mkdir -p "$out"
for set in "${sets[@]}"; do
  read -r first last <<<"${seeds[$set]}"
  recordings=()
  for ((seed = first; seed <= last; ++seed)); do
    rec="$out/$set/seed-$seed"
    recordings+=("$rec")
    if [[ ! -d "$rec" ]]; then
      # Rendered aside and renamed, so an interrupted run leaves no half recording to reuse.
      rm -rf "$rec.part"
      # shellcheck disable=SC2086  # the set's flags are words
      "$bin/binpick-sim" ${flags[$set]} --seed "$seed" --out "$rec.part" >/dev/null
      mv "$rec.part" "$rec"
    fi
  done
  "$bin/binpick-evaluate" "${recordings[@]}" "${config[@]}" "${profile[@]}" --per-frame --json "$out/$set.json" \
    >"$out/$set.txt" 2>/dev/null
  printf '%-18s %s\n' "$set" "$(grep '^frames ' "$out/$set.txt")"
  printf '%-18s %s\n' "" "$(grep '^all ' "$out/$set.txt")"
done
