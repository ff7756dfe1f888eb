#!/usr/bin/env bash
# Runs every libFuzzer harness for SECONDS seconds from the seed corpus; fails on any crash.
# Usage: test/fuzz/smoke.sh BUILD_DIR SECONDS     (BUILD_DIR configured with CC=clang CXX=clang++ -DLABSEQ_FUZZ=ON)
set -uo pipefail
build=${1:?usage: smoke.sh BUILD_DIR SECONDS}
secs=${2:-60}
here=$(cd "$(dirname "$0")" && pwd)
artifacts="$build/test/fuzz/artifacts"
mkdir -p "$artifacts"
status=0
for harness in fuzz_lexer fuzz_parser fuzz_lint; do
  bin="$build/test/fuzz/$harness"
  if [ ! -x "$bin" ]; then
    echo "smoke.sh: $bin not built (ninja -C $build $harness)" >&2
    status=1
    continue
  fi
  work=$(mktemp -d)
  cp "$here"/corpus/* "$work"/ 2>/dev/null || true
  cp "$build"/test/fuzz/corpus/* "$work"/ 2>/dev/null || true
  echo "== $harness for ${secs}s"
  if ! "$bin" -max_total_time="$secs" -dict="$here/seq.dict" -max_len=8192 -timeout=10 -rss_limit_mb=2048 \
       -print_final_stats=1 -artifact_prefix="$artifacts/$harness-" "$work" 2>"$artifacts/$harness.log"; then
    echo "smoke.sh: $harness FAILED, see $artifacts/$harness.log and $artifacts/$harness-*" >&2
    tail -n 40 "$artifacts/$harness.log" >&2
    status=1
  else
    grep -E "stat::number_of_executed_units|cov:|Done" "$artifacts/$harness.log" | tail -n 3
  fi
  rm -rf "$work"
done
exit $status
