#!/usr/bin/env bash
# Every benchmark of the project in one run, each as a ratio against a baseline measured in the
# same process and the same rounds (the machine is shared: absolute times move with its load,
# the ratios much less). Prints RESULT lines per section and a summary of the targets at the
# end; BENCHMARKS.md holds the latest numbers and what they mean.
#
#   1. core: Compensator::compensate and the minimal d_exact + gravity + rotation path, ns per
#      sample and the ratio to a loop that only reads and writes the same data
#      (crates/accalign-core/benches/compensate.rs, criterion + interleaved rounds)
#   2. python: accalign.d_terms on 1e6 samples against NumPy (bench/py_bench.py), the package
#      built by maturin into .venv as scripts/test-all does
#   3. replay of a one-hour 200 Hz flight (bench/one_hour.toml, simulated here): input and
#      output messages per second with and without --no-copy-input, and the ratio to a raw
#      read + CDR decode with the mcap crate and to the write floor (that read, then the
#      replay's own output messages written with mcap on one thread; benches/replay.rs), then a
#      profile of the CLI replay (perf if it works here, else valgrind --tool=callgrind); and
#      the replay with the gyros (attitude matching) against --no-gyros, as a ratio
#   4. peak RSS of `accalign replay` on a six-minute flight and on the one-hour one (10×)
#   5. a campaign of 20 copies of the six-minute flight: `replay --dir --jobs 2` against
#      `--jobs 1` (rounds interleaved), and the peak RSS of each against the single log's
#
# Usage: bench/run.sh            (from anywhere; about 10 minutes with the builds)
#        BENCH_QUICK=1 bench/run.sh   (fewer rounds, shorter criterion runs)
# Environment: CARGO_TARGET_DIR (default target-bench), ACCALIGN_PY_TARGET_DIR (default
# target-py, as scripts/test-all), BENCH_SKIP_PYTHON=1, BENCH_SKIP_PROFILE=1.
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$root/target-bench}"
quick="${BENCH_QUICK:-0}"
if [ "$quick" = 1 ]; then
  core_rounds=5 replay_rounds=1 py_rounds=3 crit=(--warm-up-time 0.5 --measurement-time 1)
else
  core_rounds=15 replay_rounds=3 py_rounds=7 crit=(--warm-up-time 1 --measurement-time 3)
fi
tmp="$(mktemp -d "${TMPDIR:-/tmp}/accalign-bench.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT
results="$tmp/results.txt"
: >"$results"

step() { printf '\n== %s\n' "$*"; }
# Runs a command into last.log (shown whole if it fails), prints its RESULT lines and keeps
# them for the summary.
collect() {
  if ! "$@" >"$tmp/last.log" 2>&1; then
    cat "$tmp/last.log"
    echo "error: $* failed" >&2
    exit 1
  fi
  grep '^RESULT' "$tmp/last.log" | tee -a "$results"
}

step "machine"
cpu="$(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //')"
mem_kb="$(grep -m1 MemTotal /proc/meminfo | awk '{print $2}')"
echo "nproc: $(nproc)"
echo "cpu: $cpu, $(grep -m1 'cpu MHz' /proc/cpuinfo | sed 's/.*: //') MHz, cache $(grep -m1 'cache size' /proc/cpuinfo | sed 's/.*: //')"
echo "memory: $((mem_kb / 1024)) MiB"
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "rustc: $(rustc --version)"
echo "command: bench/run.sh (BENCH_QUICK=$quick, CARGO_TARGET_DIR=$CARGO_TARGET_DIR)"

step "build (release)"
cargo build --release --locked -p accalign-cli
cargo bench --locked -p accalign-core -p accalign-cli --no-run 2>&1 | grep -v '^ *Compiling' || true
accalign="$CARGO_TARGET_DIR/release/accalign"

step "1. core compensation per sample (criterion, then interleaved rounds)"
ACCALIGN_BENCH_ROUNDS=$core_rounds collect \
  cargo bench --locked -p accalign-core --bench compensate -- "${crit[@]}"
grep -E '^compensate/|time:|thrpt:' "$tmp/last.log" | head -60 || true

if [ "${BENCH_SKIP_PYTHON:-0}" != 1 ]; then
  step "2. python: accalign.d_terms vs NumPy on 1e6 samples"
  venv="$root/.venv"
  python3 -m venv "$venv"
  "$venv/bin/python" -m pip install --quiet --upgrade pip
  "$venv/bin/python" -m pip install --quiet maturin numpy
  (cd crates/accalign-py &&
    VIRTUAL_ENV="$venv" CARGO_TARGET_DIR="${ACCALIGN_PY_TARGET_DIR:-$root/target-py}" \
      "$venv/bin/maturin" develop --release --locked --quiet)
  collect "$venv/bin/python" bench/py_bench.py --rounds "$py_rounds"
fi

step "3. replay of a one-hour 200 Hz flight"
"$accalign" --no-progress simulate bench/one_hour.toml -o "$tmp/one_hour.mcap" --force
"$accalign" --no-progress simulate bench/six_minutes.toml -o "$tmp/six_minutes.mcap" --force
ls -l "$tmp"/*.mcap | awk '{print $5, $9}'
ACCALIGN_BENCH_LOG="$tmp/one_hour.mcap" ACCALIGN_BENCH_ROUNDS=$replay_rounds collect \
  cargo bench --locked -p accalign-cli --bench replay -- "${crit[@]}"
grep -E '^replay/|time:|thrpt:' "$tmp/last.log" | head -40 || true

if [ "${BENCH_SKIP_PROFILE:-0}" != 1 ]; then
  step "3b. where the replay's time goes (CLI, one hour, input copied)"
  if perf stat -e task-clock -o /dev/null true >/dev/null 2>&1; then
    perf record -q -o "$tmp/perf.data" -- \
      "$accalign" --no-progress replay "$tmp/one_hour.mcap" -o "$tmp/out.mcap" --force >/dev/null 2>&1
    echo "perf record, top 25 functions (self time):"
    perf report -i "$tmp/perf.data" --stdio --no-children -F overhead,sym 2>/dev/null |
      grep -E '^ +[0-9]' | head -25 || true
  elif command -v valgrind >/dev/null; then
    valgrind --tool=callgrind --callgrind-out-file="$tmp/callgrind.out" \
      "$accalign" --no-progress replay "$tmp/six_minutes.mcap" -o "$tmp/out.mcap" --force \
      >/dev/null 2>"$tmp/callgrind.log"
    echo "callgrind (six minutes), top 25 functions (instructions, self):"
    callgrind_annotate "$tmp/callgrind.out" 2>/dev/null | grep -E '^ *[0-9,]+ ' | head -25 || true
  else
    echo "neither perf nor valgrind: no profile"
  fi
fi

step "4. peak RSS of replay: six minutes against one hour (10x longer)"
peak_rss_kb() {
  python3 - "$@" <<'EOF'
import resource, subprocess, sys
subprocess.run(sys.argv[1:], check=True, stdout=subprocess.DEVNULL)
print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)
EOF
}
for log in six_minutes one_hour; do
  for copy in "" --no-copy-input; do
    kb="$(peak_rss_kb "$accalign" --no-progress replay "$tmp/$log.mcap" -o "$tmp/out.mcap" --force $copy)"
    label="${copy:+_no_copy}"
    echo "RESULT rss.$log$label peak_rss_kb=$kb" | tee -a "$results"
  done
done

step "5. campaign: 20 copies of the six-minute flight, --jobs 2 against --jobs 1"
mkdir -p "$tmp/campaign"
for i in $(seq -w 1 20); do ln -f "$tmp/six_minutes.mcap" "$tmp/campaign/flight$i.mcap"; done
python3 - "$accalign" "$tmp" "$replay_rounds" <<'EOF' | tee -a "$results"
import resource, subprocess, sys, time
accalign, tmp, rounds = sys.argv[1], sys.argv[2], int(sys.argv[3])
def cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime
def campaign(jobs):
    cmd = [accalign, "--no-progress", "replay", "--dir", f"{tmp}/campaign", "--jobs", str(jobs),
           "--output-dir", f"{tmp}/campaign_out", "--force", "--table", f"{tmp}/table{jobs}.csv"]
    t, c = time.perf_counter(), cpu()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t, cpu() - c
best = {1: (float("inf"), 0.0), 2: (float("inf"), 0.0)}
for _ in range(max(rounds, 2)):
    for jobs in (1, 2):
        best[jobs] = min(best[jobs], campaign(jobs))
# one log's replay already runs on more than one core (the output's compression thread): on
# n cores --jobs can gain at most n / (CPU seconds per wall second of --jobs 1)
cores = best[1][1] / best[1][0]
print(f"RESULT campaign.jobs1 seconds={best[1][0]:.3f} cores_used={cores:.3f} bound_2_cores={2 / cores:.3f}")
print(f"RESULT campaign.jobs2 seconds={best[2][0]:.3f} speedup={best[1][0] / best[2][0]:.3f}")
EOF
for jobs in 1 2; do
  kb="$(peak_rss_kb "$accalign" --no-progress replay --dir "$tmp/campaign" --jobs $jobs --output-dir "$tmp/campaign_out" --force)"
  echo "RESULT rss.campaign_jobs$jobs peak_rss_kb=$kb" | tee -a "$results"
done
cmp "$tmp/table1.csv" "$tmp/table2.csv" && echo "tables of --jobs 1 and --jobs 2: identical"

step "summary (targets)"
python3 - "$results" <<'EOF'
import re, sys
vals = {}
for line in open(sys.argv[1]):
    parts = line.split()
    key = parts[1]
    for kv in parts[2:]:
        k, _, v = kv.partition("=")
        try:
            vals[f"{key}.{k}"] = float(v)
        except ValueError:
            vals[f"{key}.{k}"] = v

def get(k):
    return vals.get(k, float("nan"))

rows = []
def target(what, value, ok, goal):
    rows.append((what, value, "holds" if ok else "MISSED", goal))

for path in ("minimal_cached", "minimal", "compensate_cached", "compensate"):
    ns = get(f"core.stream.{path}.ns_per_sample")
    r = get(f"core.stream.{path}.ratio_to_floor")
    target(f"core {path}: ns/sample (1 Mi streamed)", f"{ns:.1f}", ns <= 40, "<= 40 ns")
    target(f"core {path}: ratio to memory floor", f"{r:.2f}", r <= 4, "<= 4x")
if "py.d_terms.speedup" in vals:
    s = get("py.d_terms.speedup")
    target("python d_terms vs NumPy (1e6)", f"{s:.2f}x", s >= 10, ">= 10x")
for mode in ("copy_input", "no_copy_input"):
    mps = get(f"replay.{mode}.input_msgs_per_s")
    r = get(f"replay.{mode}.ratio_to_read_decode")
    target(f"replay {mode}: input msgs/s", f"{mps / 1e6:.3f} M", mps >= 1.5e6, ">= 1.5 M/s")
    target(f"replay {mode}: ratio to read+decode", f"{r:.2f}", r <= 2.0, "<= 2.0")
    f = get(f"replay.{mode}.ratio_to_floor")
    target(f"replay {mode}: ratio to the write floor (1 thread)", f"{f:.2f}", f <= 0.75, "<= 0.75")
r = get("replay.gyros.ratio_to_no_gyros")
target("replay: with gyros / specific force alone", f"{r:.2f}", r <= 1.5, "<= 1.5x")
for sfx in ("", "_no_copy"):
    a, b = get(f"rss.six_minutes{sfx}.peak_rss_kb"), get(f"rss.one_hour{sfx}.peak_rss_kb")
    target(f"peak RSS 1 h / 6 min{sfx.replace('_', ' ')}", f"{b / a:.2f} ({a / 1024:.1f} -> {b / 1024:.1f} MiB)", b <= 1.2 * a, "<= 1.2x")
s = get("campaign.jobs2.speedup")
bound = get("campaign.jobs1.bound_2_cores")
target("campaign of 20 logs: --jobs 2 speed-up over --jobs 1", f"{s:.2f}x (bound {bound:.2f}x)", s >= 1.7, ">= 1.7x")
one = get("rss.six_minutes.peak_rss_kb")
for jobs in (1, 2):
    kb = get(f"rss.campaign_jobs{jobs}.peak_rss_kb")
    target(f"campaign --jobs {jobs}: peak RSS per job / one log", f"{kb / jobs / one:.2f} ({kb / 1024:.1f} MiB)", kb / jobs <= 1.2 * one, "<= 1.2x")
w = max(len(r[0]) for r in rows)
for what, value, verdict, goal in rows:
    print(f"{what:<{w}}  {value:>28}  {goal:>10}  {verdict}")
EOF
