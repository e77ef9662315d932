#!/usr/bin/env bash
# Regenerates a suite's committed baseline (default: ci), so that the gate holds on every x86-64
# CPU. First a run that emulates a CPU without AVX2 and FMA (Embree's SSE4.2 kernels, glibc's
# non-FMA maths) measures the spread across instruction sets; then `kinsim regress --update`
# writes the baseline from this build, each tolerance that spread exceeds widened to cover it
# (the entry's `note` says so). Usage: scripts/update-baseline.sh [SUITE]
set -euo pipefail
cd "$(dirname "$0")/.."
suite=${1:-ci}
other=$(mktemp -d)
trap 'rm -rf "$other"' EXIT
KINSIM_EMBREE_ISA=sse4.2 GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA,-AVX512F \
  build/kinsim run --suite "$suite" --seeds 3 --no-images --out "$other"
build/kinsim regress --suite "$suite" --baseline "reports/baselines/$suite.json" --update \
  --spread-from "$other/report.json"
