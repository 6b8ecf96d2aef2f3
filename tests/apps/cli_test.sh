#!/usr/bin/env bash
# The CLI's promises: --help works, bad input exits 2 with a message naming it,
# and a failed run leaves no output file behind.
set -u
strnav="$1"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
expect() {  # expect CODE PATTERN -- command...
  local code="$1" pattern="$2"; shift 3
  local out rc
  out=$("$@" 2>&1); rc=$?
  if [ "$rc" -ne "$code" ]; then echo "FAIL: '$*' exited $rc, expected $code: $out"; fail=1; return; fi
  if ! grep -q -- "$pattern" <<<"$out"; then echo "FAIL: '$*' output lacks '$pattern': $out"; fail=1; return; fi
  echo "ok: $*"
}
expect 0 "Subcommands" -- "$strnav" --help
expect 0 "random" -- "$strnav" bench qp --help
expect 2 "strnav:" -- "$strnav"
expect 2 "subcommand" -- "$strnav" no_such_command
expect 2 "only --random" -- "$strnav" bench qp --json "$tmp/x.json"
expect 2 "problems" -- "$strnav" bench qp --random --problems -3
expect 2 "problems" -- "$strnav" bench qp --random --problems abc
[ -e "$tmp/x.json" ] && { echo "FAIL: output written on a failed run"; fail=1; }
expect 0 "active_set" -- "$strnav" solvers
# A small real run writes its JSON with the B4 keys.
expect 0 "status errors" -- "$strnav" bench qp --random --problems 40 --json "$tmp/qp.json"
for key in '"problems": 40' '"status_errors": 0' '"max_kkt_residual"'; do
  grep -q "$key" "$tmp/qp.json" || { echo "FAIL: $tmp/qp.json lacks $key"; fail=1; }
done
# An output path that cannot be written: error, exit non-zero, nothing left behind.
mkdir -p "$tmp/ro"; chmod 500 "$tmp/ro"
if [ "$(id -u)" -ne 0 ]; then
  expect 1 "cannot" -- "$strnav" bench qp --random --problems 4 --json "$tmp/ro/qp.json"
fi
expect 1 "cannot" -- "$strnav" bench qp --random --problems 4 --json "/proc/strnav/qp.json"
exit $fail
