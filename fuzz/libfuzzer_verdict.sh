# Sourced by fuzz/run_fuzz.sh and fuzz/run_reader_fuzz.sh: what a libFuzzer
# run's exit status and log say, in one place.
#
# libfuzzer_verdict NAME RC LOG ARTIFACTS: on failure prints the log's tail
# and the reproducers and returns 1; otherwise sets FUZZ_RUNS, FUZZ_SPEED
# (executions per second) and FUZZ_COVERAGE (edges) from the log.
libfuzzer_verdict() {
  local name="$1" rc="$2" log="$3" artifacts="$4"
  if [ "$rc" -ne 0 ]; then
    tail -n 60 "$log" >&2
    echo "$name FAILED (exit $rc); reproducer(s) in $artifacts:" >&2
    ls -l "$artifacts" >&2 || true
    return 1
  fi
  FUZZ_RUNS=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  FUZZ_SPEED=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  FUZZ_COVERAGE=$(grep -o 'cov: [0-9]*' "$log" | tail -n 1 | grep -o '[0-9]*$' || echo "?")
}
