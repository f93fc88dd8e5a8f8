#!/usr/bin/env bash
# The launcher `tograsp`: --help, --version and every command's --help word for word as
# tograsp-cli prints them, without LibTorch among its libraries; any other command line run by
# tograsp-cli with its exit code and streams; a launcher without tograsp-cli beside it refuses
# with one line.
set -euo pipefail
tograsp=$1 cli=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
for a in --help -h --version; do
  diff <("$tograsp" $a) <("$cli" $a) > /dev/null || fail "tograsp $a differs from tograsp-cli $a"
done
"$tograsp" --help | grep -q "^Usage: tograsp \[OPTIONS\] SUBCOMMAND" || fail "usage line"
! ldd "$tograsp" | grep -q "libtorch\|libopencv\|libpcl" || fail "the launcher links heavy libraries"
set +e
"$tograsp" --threads -3 hand info > "$work/out" 2> "$work/err"; rc=$?
set -e
[[ $rc == 2 ]] || fail "exit code $rc for --threads -3 (expected 2, as tograsp-cli)"
[[ ! -s $work/out ]] || fail "output on stdout for a refused command"
grep -q "^tograsp: error: --threads: -3: expected a number >= 0" "$work/err" || fail "message: $(cat "$work/err")"
"$tograsp" hand info | grep -q "| thumb |" || fail "hand info through the launcher"
cp "$tograsp" "$work/tograsp"
set +e
msg=$("$work/tograsp" hand info 2>&1); rc=$?
set -e
[[ $rc == 1 && $(wc -l <<< "$msg") == 1 && $msg == *"cannot run $work/tograsp-cli"* ]] ||
  fail "a launcher alone: rc $rc, '$msg'"
# A command's help comes from the launcher itself (the copy alone answers it), as tograsp-cli's.
for c in "objects generate" "grasp" "togt train" "view simulate" "bench tog"; do
  diff <("$work/tograsp" $c --help) <("$cli" $c -h) > /dev/null ||
    fail "tograsp $c --help differs from tograsp-cli's"
done
! "$work/tograsp" objects frobnicate --help > /dev/null 2>&1 || fail "an unknown command's help"
! TOGRASP_MODELS=$work "$work/tograsp" grasp --help > /dev/null 2>&1 ||
  fail "TOGRASP_MODELS set: the help must come from tograsp-cli (it shows that folder)"
echo "launcher ok"
