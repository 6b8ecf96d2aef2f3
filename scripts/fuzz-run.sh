#!/usr/bin/env bash
# Runs the fuzz targets of a STRNAV_FUZZ build one after another, each for SECONDS on
# one core, from the seed corpora of scripts/fuzz-corpus.py (made when missing).
# Usage: fuzz-run.sh BUILD_DIR SECONDS [TARGET...]   (default: every target)
# With FUZZ_RUNS=N in the environment a target stops after N inputs, SECONDS being only
# the bound: every machine, however fast, tries as many inputs from the fixed seed (a
# run bounded by time alone tries more on a faster machine, and finds what a slower one
# did not). The inputs can still differ a little between runs: libFuzzer's comparison
# tracing sees addresses, which ASLR moves.
# Prints one line per target: executions, coverage (cov/ft of libFuzzer's last line),
# and the finding if any (a crash, leak, timeout of 10 s, or out of memory); the input
# that caused it is BUILD_DIR/fuzz/artifacts/TARGET-*. Exits 1 when any target found one.
set -uo pipefail
build=$1
seconds=$2
shift 2
src=$(cd "$(dirname "$0")/.." && pwd)
corpus=$build/fuzz/corpus
artifacts=$build/fuzz/artifacts
logs=$build/fuzz/logs
mkdir -p "$artifacts" "$logs"
if [ ! -d "$corpus" ]; then
  python3 "$src/scripts/fuzz-corpus.py" "$src" "$corpus" "$build/apps/strnav" || exit 1
fi
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then mapfile -t targets < "$build/fuzz/targets.txt"; fi
export LSAN_OPTIONS="suppressions=$src/tests/sanitize/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"

failed=0
printf '%-16s %8s %10s %7s %7s  %s\n' target seconds execs cov ft finding
for t in "${targets[@]}"; do
  mkdir -p "$corpus/$t"
  log=$logs/$t.log
  start=$(date +%s)
  # A fixed seed: the same inputs in the same order on every run (CI repeats itself).
  runs=()
  if [ -n "${FUZZ_RUNS:-}" ]; then runs=(-runs="$FUZZ_RUNS"); fi
  "$build/tests/fuzz/fuzz_$t" -seed=1 "${runs[@]}" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -close_fd_mask=1 -artifact_prefix="$artifacts/$t-" "$corpus/$t" \
    > "$log" 2>&1
  rc=$?
  took=$(( $(date +%s) - start ))
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  last=$(grep -E '^#[0-9]+' "$log" | tail -1)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<< "$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<< "$last")
  finding=none
  if [ $rc -ne 0 ]; then
    failed=1
    finding=$(grep -m1 -E 'ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error:|strnav fuzz finding|==ERROR' "$log" \
              | cut -c1-160)
    finding="${finding:-exit $rc} (see $log)"
  fi
  printf '%-16s %8s %10s %7s %7s  %s\n' "$t" "$took" "${execs:-?}" "${cov:-?}" "${ft:-?}" "$finding"
done
exit $failed
