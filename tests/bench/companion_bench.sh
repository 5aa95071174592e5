#!/usr/bin/env bash
# The two companion clients side by side in one run, against one `holonav --sim --no-companion`
# on loopback: the C# companion core (holonav-companion.exe under Mono, paired with a code from
# the HTTP API) and the simulated app (holonav-bench-companion, C++), each streaming poses at
# 60 Hz for S seconds, R rounds each, alternating. Prints a Markdown table of medians.
#   tests/bench/companion_bench.sh BUILD_DIR [SECONDS] [ROUNDS]
set -euo pipefail
build=$(cd "${1:?build dir}" && pwd); seconds=${2:-10}; rounds=${3:-3}
dir=$(mktemp -d)
trap 'kill "$pid" 2>/dev/null || true; rm -rf "$dir"' EXIT
"$build/module/holonav" --sim --no-companion --port 0 --http-port 0 --state-dir "$dir" > "$dir/out" 2>&1 &
pid=$!
for _ in $(seq 200); do grep -q "open http" "$dir/out" && break; sleep 0.05; done
port=$(grep -o 'listens on port [0-9]*' "$dir/out" | grep -o '[0-9]*$')
http=$(grep -o 'open http://127.0.0.1:[0-9]*' "$dir/out" | grep -o '[0-9]*$')
key=$(cat "$dir/holonav-operator-key"); token=$(cat "$dir/holonav-token")
exe="$build/hololens-bridge/companion-app/holonav-companion.exe"
for r in $(seq "$rounds"); do
  code=$(curl -s -X POST -H "Authorization: Bearer $key" -H 'Content-Type: application/json' \
    "http://127.0.0.1:$http/api/pair" | python3 -c 'import json,sys; print(json.load(sys.stdin)["code"])')
  (cd "$(dirname "$exe")" && mono "$exe" --port "$port" --code "$code" --tokens "$dir/app-$r.json" \
    --seconds "$seconds") | tail -n 1 > "$dir/cs-$r.json"
  "$build/tests/bench/holonav-bench-companion" --port "$port" --token "$token" --seconds "$seconds" \
    > "$dir/cpp-$r.json"
done
python3 - "$dir" "$rounds" "$seconds" <<'PY'
import json, statistics, sys
d, rounds, seconds = sys.argv[1], int(sys.argv[2]), sys.argv[3]
rows = {"C# companion core (Mono)": "cs", "simulated app (C++)": "cpp"}
print(f"| client ({rounds} rounds of {seconds} s at 60 Hz, medians) | pose rate | echo latency median | echo p95 | echoes / sent |")
print("|---|---|---|---|---|")
for name, k in rows.items():
    rs = [json.load(open(f"{d}/{k}-{r}.json")) for r in range(1, rounds + 1)]
    m = lambda key: statistics.median(x[key] for x in rs)
    print(f"| {name} | {m('pose_rate_hz'):.1f} Hz | {m('echo_latency_ms_median'):.2f} ms | "
          f"{m('echo_latency_ms_p95'):.2f} ms | {sum(x['echoes'] for x in rs)} / {sum(x['poses_sent'] for x in rs)} |")
PY
