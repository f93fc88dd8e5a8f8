#!/usr/bin/env bash
# Trains every release model, stage by stage, into one folder (default: train-run/):
#   objects -> human grasps -> synthetic and activity sets -> HOPS, segmentation -> mining ->
#   stability labels -> TOG-S -> TOG-T (mined: the paper's chain; ground truth: the upper bound)
#   -> evaluations.
# Resumable: run it again with the same folder and it skips finished stages and resumes the one
# that was cut (every stage takes --resume). Sizes can be changed by environment variables
# (defaults: the release run of models/MODELS.md). Prints a progress line per stage, the wall
# time of each (also in <out>/times.md) and, at the end, the evaluation tables.
#
#   scripts/train-models.sh [OUT]              # the release run
#   TOGRASP_OBJECTS=20 TOGRASP_SYNTH=2000 … scripts/train-models.sh small-run
#   TOGRASP_UNTIL=seg scripts/train-models.sh OUT   # stop after that stage
#   scripts/install-models.sh OUT [NAME…]       # then copy chosen models into models/
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-train-run}
T=${TOGRASP_BIN:-${TOGRASP_BUILD_DIR:-build}/apps/tograsp/tograsp}
[[ -x $T ]] || { echo "train-models: $T is not built (run scripts/build.sh)" >&2; exit 2; }

OBJECTS=${TOGRASP_OBJECTS:-300}             # procedural objects per category
REALISTIC=${TOGRASP_REALISTIC:-4}           # realistic human grasps per object (HOPS images)
TASK_GRASPS=${TOGRASP_TASK_GRASPS:-4}       # ground-truth task grasps per object and task
SYNTH=${TOGRASP_SYNTH:-50000}               # synthetic HOPS samples
ACTIVITY=${TOGRASP_ACTIVITY:-5000}          # activity images (test-split objects, task labels)
ACTIVITY_VAL=${TOGRASP_ACTIVITY_VAL:-3000}  # activity images of val-split objects (mining's tuning)
HOPS_EPOCHS=${TOGRASP_HOPS_EPOCHS:-10}
SEG_EPOCHS=${TOGRASP_SEG_EPOCHS:-6}
SEG_SYNTH=${TOGRASP_SEG_SYNTH:-25000}       # the segmentation's synthetic images ...
SEG_LIMIT=${TOGRASP_SEG_LIMIT:-20000}       # ... of which it trains on at most this many
SEG_HANDOVER=${TOGRASP_SEG_HANDOVER:-2}     # handover grasps per train object in those images
STABILITY=${TOGRASP_STABILITY:-500}         # MuJoCo-labelled candidates per object
STABILITY_WIDE=${TOGRASP_STABILITY_WIDE:-300}  # the same for the wide gripper
TOGS_EPOCHS=${TOGRASP_TOGS_EPOCHS:-8}
TOGS_WIDE_EPOCHS=${TOGRASP_TOGS_WIDE_EPOCHS:-16}
TOGT_EPOCHS=${TOGRASP_TOGT_EPOCHS:-12}
YCB=${TOGRASP_YCB:-../shared/data/ycb}      # real meshes for the real-mesh evaluations ('none': skip)
STABILITY_YCB=${TOGRASP_STABILITY_YCB:-500}  # MuJoCo-labelled candidates per real mesh and gripper
SEED=${TOGRASP_SEED:-1}
UNTIL=${TOGRASP_UNTIL:-}                    # the last stage to run (default: all of them)

mkdir -p "$out/.done"
lib=$out/lib
times=$out/times.md
[[ -f $times ]] || printf '| stage | wall (s) |\n|---|---|\n' > "$times"
stages=(objects grasps-realistic grasps-task synth activity hops seg-data seg mine mine-val stability togs
        stability-wide togs-wide stability-ycb togt-mined grasps-truth togt-truth eval)
n=${#stages[@]}
i=0
[[ -z $UNTIL || " ${stages[*]} " == *" $UNTIL "* ]] ||
  { echo "train-models: TOGRASP_UNTIL=$UNTIL: expected one of: ${stages[*]}" >&2; exit 2; }

# run STAGE CMD…: skipped when done; otherwise timed, its log in <out>/logs/STAGE.log.
run() {
  local stage=$1
  shift
  i=$((i + 1))
  if [[ -f $out/.done/$stage ]]; then
    echo "[$i/$n] $stage: done earlier"
  else
    run_stage "$stage" "$@"
  fi
  [[ $stage != "$UNTIL" ]] || { echo "train-models: stopped after $stage (TOGRASP_UNTIL)"; exit 0; }
}
run_stage() {
  local stage=$1
  shift
  mkdir -p "$out/logs"
  echo "[$i/$n] $stage: running ($(date +%H:%M:%S), log $out/logs/$stage.log)"
  local t0=$SECONDS
  if ! "$@" >> "$out/logs/$stage.log" 2>&1; then
    echo "train-models: stage $stage failed; see $out/logs/$stage.log (rerun to resume)" >&2
    tail -5 "$out/logs/$stage.log" >&2
    exit 1
  fi
  local dt=$((SECONDS - t0))
  echo "| $stage | $dt |" >> "$times"
  touch "$out/.done/$stage"
  echo "[$i/$n] $stage: finished in ${dt} s"
}

g=(--seed "$SEED")
stage_objects() { "$T" "${g[@]}" objects generate --count "$OBJECTS" --out "$lib" --resume; }
stage_realistic() {
  "$T" "${g[@]}" grasps plan --lib "$lib" --per-object "$REALISTIC" --resume
}
# Ground-truth task grasps of SPLITs: test (the activity set and every TOG-T evaluation) and
# val (TOG-T's validation) before HOPS; train (the ground-truth upper bound) only before the
# model that needs it, so the paper's chain is not held up by it.
task_grasps() {
  for split in "$@"; do
    for t in pour cut stir handover; do
      "$T" "${g[@]}" grasps plan --lib "$lib" --task "$t" --split "$split" \
        --per-object "$TASK_GRASPS" --resume
    done
  done
}
stage_task() { task_grasps test val; }
stage_truth() { task_grasps train; }
stage_synth() {
  "$T" "${g[@]}" synth generate --lib "$lib" --grasps "$lib/grasps/realistic" --count "$SYNTH" \
    --out "$out/synth" --resume
}
stage_activity() {
  "$T" "${g[@]}" synth generate --lib "$lib" --grasps "$lib/grasps" --activity \
    --count "$ACTIVITY" --out "$out/activity" --resume
}
# A training command given --resume only when its checkpoint exists.
resume_if() { [[ -f $1 ]] && echo --resume || true; }
stage_hops() {
  "$T" "${g[@]}" hops train --data "$out/synth" --out "$out/models/hops" --epochs "$HOPS_EPOCHS" \
    --position-weight 100 \
    $(resume_if "$out/models/hops/last.pt")
}
# The segmentation's images show hands on every part of the train objects (realistic grasps
# and handover grasps, on the blade, bowl or cap): with hands on handles only it learns "the
# part beside the hand is the base", and tells no end of a knife held by its blade.
stage_seg_data() {
  "$T" "${g[@]}" grasps plan --lib "$lib" --task handover --split train \
    --per-object "$SEG_HANDOVER" --out "$out/seg-grasps/handover" --resume
  for f in "$lib"/grasps/realistic/*/*.jsonl; do
    local c rel
    c=$(basename "$(dirname "$f")") rel=$c/$(basename "$f")
    mkdir -p "$out/seg-grasps/mix/$c"
    cat "$f" > "$out/seg-grasps/mix/$rel"
    [[ ! -f $out/seg-grasps/handover/$rel ]] || cat "$out/seg-grasps/handover/$rel" >> "$out/seg-grasps/mix/$rel"
  done
  "$T" "${g[@]}" synth generate --lib "$lib" --grasps "$out/seg-grasps/mix" --count "$SEG_SYNTH" \
    --out "$out/synth-seg" --resume
}
stage_seg() {
  "$T" "${g[@]}" seg train --data "$out/synth-seg" --out "$out/models/seg" --epochs "$SEG_EPOCHS" \
    --limit "$SEG_LIMIT" \
    $(resume_if "$out/models/seg/seg.pt")
}
stage_mine() {
  ln -sfn "$(realpath "$lib")" "$out/models/library"
  "$T" "${g[@]}" mine --images "$out/activity" --labels "$out/activity/labels.txt" \
    --models "$out/models" --out "$out/mined" --truth "$out/activity/ground_truth.jsonl" \
    --overlays 250 --resume
}
# The validation activity set, mined with each way of deciding the ends (the table that chose
# mining's --image-ends and --turn-ends defaults, docs/mining.md): the image, the hand, neither.
stage_mine_val() {
  "$T" "${g[@]}" synth generate --lib "$lib" --grasps "$lib/grasps" --activity \
    --activity-split val --count "$ACTIVITY_VAL" --out "$out/activity-val" --resume
  for ends in "image knife none" "contact none knife" "none none none"; do
    set -- $ends
    "$T" "${g[@]}" mine --images "$out/activity-val" --labels "$out/activity-val/labels.txt" \
      --models "$out/models" --out "$out/mined-val-$1" --image-ends "$2" --turn-ends "$3" \
      --truth "$out/activity-val/ground_truth.jsonl" --resume
  done
}
stage_stability() {
  "$T" "${g[@]}" stability label --lib "$lib" --per-object "$STABILITY" --resume
}
stage_togs() {
  "$T" "${g[@]}" togs train --lib "$lib" --out "$out/models/togs" --epochs "$TOGS_EPOCHS" \
    $(resume_if "$out/models/togs/tog.pt")
}
# The wide gripper (Robotiq 2F-140): its own labels (<lib>/stability-robotiq-2f-140) and TOG-S
# with the local view (models/togs-robotiq-2f-140).
wide=configs/gripper-robotiq-2f-140.yaml
stage_stability_wide() {
  "$T" "${g[@]}" stability label --lib "$lib" --per-object "$STABILITY_WIDE" --gripper "$wide" \
    --resume
}
stage_togs_wide() {
  "$T" "${g[@]}" togs train --lib "$lib" --gripper "$wide" --out "$out/models/togs-robotiq-2f-140" \
    --epochs "$TOGS_WIDE_EPOCHS" --local-crop $(resume_if "$out/models/togs-robotiq-2f-140/tog.pt")
}
# The real YCB meshes (knife, spoon, bleach bottle) in a library of their own, test split, with
# MuJoCo labels for both grippers: TOG-S is evaluated on them beside the procedural test split,
# never trained on them (docs/tog.md).
ycb_lib=$out/ycb-lib
stage_stability_ycb() {
  if [[ $YCB == none || ! -d $YCB ]]; then
    echo "no real meshes at $YCB: the real-mesh evaluations are skipped"
    return
  fi
  local c name
  for c in knife:knife spoon:spoon bottle:bleach_cleanser; do
    name=${c#*:}
    [[ -d $ycb_lib/${c%%:*}/ycb_$name ]] ||
      "$T" objects import --category "${c%%:*}" --in "$YCB/$name/textured.obj" --id "ycb_$name" \
        --split test --repair --out "$ycb_lib"
  done
  "$T" "${g[@]}" stability label --lib "$ycb_lib" --per-object "$STABILITY_YCB" --resume
  "$T" "${g[@]}" stability label --lib "$ycb_lib" --per-object "$STABILITY_YCB" --gripper "$wide" \
    --resume
}
stage_togt_mined() {
  "$T" "${g[@]}" togt train --lib "$lib" --mined "$out/mined" --out "$out/models/togt" \
    --epochs "$TOGT_EPOCHS" $(resume_if "$out/models/togt/tog.pt")
}
stage_togt_truth() {
  "$T" "${g[@]}" togt train --lib "$lib" --out "$out/models/togt-truth" --epochs "$TOGT_EPOCHS" \
    $(resume_if "$out/models/togt-truth/tog.pt")
}
stage_eval() {
  rm -rf "$out/eval"
  "$T" "${g[@]}" hops eval --model release="$out/models/hops" --data "$out/synth" \
    --out "$out/eval/hops"
  "$T" "${g[@]}" seg eval --model "$out/models/seg" --data "$out/synth-seg" --out "$out/eval/seg"
  "$T" "${g[@]}" togs eval --model "$out/models/togs" --lib "$lib" --out "$out/eval/togs"
  "$T" "${g[@]}" togs eval --model "$out/models/togs-robotiq-2f-140" --lib "$lib" \
    --gripper "$wide" --out "$out/eval/togs-robotiq-2f-140"
  if [[ -d $ycb_lib/stability ]]; then
    "$T" "${g[@]}" togs eval --model "$out/models/togs" --lib "$ycb_lib" --out "$out/eval/togs-ycb"
    "$T" "${g[@]}" togs eval --model "$out/models/togs-robotiq-2f-140" --lib "$ycb_lib" \
      --gripper "$wide" --out "$out/eval/togs-robotiq-2f-140-ycb"
  fi
  "$T" "${g[@]}" togt eval --model "$out/models/togt" --lib "$lib" --out "$out/eval/togt"
  "$T" "${g[@]}" togt eval --model "$out/models/togt-truth" --lib "$lib" \
    --out "$out/eval/togt-truth"
}

run objects stage_objects
run grasps-realistic stage_realistic
run grasps-task stage_task
run synth stage_synth
run activity stage_activity
run hops stage_hops
run seg-data stage_seg_data
run seg stage_seg
run mine stage_mine
run mine-val stage_mine_val
run stability stage_stability
run togs stage_togs
run stability-wide stage_stability_wide
run togs-wide stage_togs_wide
run stability-ycb stage_stability_ycb
run togt-mined stage_togt_mined
run grasps-truth stage_truth
run togt-truth stage_togt_truth
run eval stage_eval

echo
cat "$times"
for f in hops seg togs togs-ycb togs-robotiq-2f-140 togs-robotiq-2f-140-ycb togt togt-truth; do
  [[ -f $out/eval/$f/eval.md ]] || continue  # the -ycb ones need the real meshes
  echo
  echo "## $f"
  cat "$out/eval/$f/eval.md"
done
echo
echo "## mining"
cat "$out/mined/eval.md"
