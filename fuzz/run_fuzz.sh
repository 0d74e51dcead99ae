#!/usr/bin/env bash
# Builds fuzz/decode_fuzz.c with clang's libFuzzer, AddressSanitizer and
# UndefinedBehaviorSanitizer, and fuzzes the protocol decoders for a while.
# Fails on any crash, sanitizer report, leak, allocation above the malloc
# limit, or when clang or its libFuzzer runtime is missing (scripts/setup
# installs clang and libclang-rt-14-dev).
#
# Usage: fuzz/run_fuzz.sh [SECONDS (default 30)] [WORK_DIR (default a temp dir)]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(dirname "$here")"
seconds="${1:-30}"
work="${2:-}"
if [ -z "$work" ]; then
  work="$(mktemp -d)"
  trap 'rm -rf "$work"' EXIT
fi
mkdir -p "$work"

clang="${CLANG:-clang}"
if ! command -v "$clang" >/dev/null 2>&1; then
  echo "run_fuzz: '$clang' not found; install clang and libclang-rt-14-dev (scripts/setup does)" >&2
  exit 1
fi

exe="$work/decode_fuzz"
# -fno-sanitize-recover: undefined behaviour stops the run instead of only
# printing a line.
"$clang" -std=c99 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all \
  -Wall -Wextra -I"$root/include" -I"$root/src" \
  "$here/decode_fuzz.c" "$root/src/link/wire.c" "$root/src/link/transport.c" -o "$exe" ||
  { echo "run_fuzz: cannot build the fuzzer (is libclang-rt-14-dev installed?)" >&2; exit 1; }

# New inputs go to a scratch corpus; the seeds in fuzz/corpus stay as they are.
mkdir -p "$work/corpus" "$work/artifacts"
log="$work/fuzz.log"
set +e
ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=0" \
UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1" \
"$exe" -max_total_time="$seconds" -malloc_limit_mb=64 -rss_limit_mb=512 -timeout=10 \
  -max_len=65536 -print_final_stats=1 -artifact_prefix="$work/artifacts/" \
  "$work/corpus" "$here/corpus" >"$log" 2>&1
rc=$?
set -e
. "$here/libfuzzer_verdict.sh"
libfuzzer_verdict run_fuzz "$rc" "$log" "$work/artifacts" || exit 1
grep '^stat::' "$log" || true
echo "run_fuzz: passed: $FUZZ_RUNS runs in ${seconds} s ($FUZZ_SPEED exec/s)"
