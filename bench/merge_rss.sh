#!/bin/bash
# Peak memory and time of `lotus merge` against the number of rows (studies/store/README.md,
# "Shards and merge"): synthetic sweep shards of 10^4 and 10^5 rows (or the counts given), each
# row a 500-byte CSV line as a mission sweep writes, 16 shards, written straight into the store's
# SQLite format by Debian's Python (nothing is flown); then `lotus merge` under /usr/bin/time -v.
# A streaming merge keeps its peak RSS flat as the rows grow; one that holds the rows grows by
# about their size (50 MB at 10^5 rows).
#   bash bench/merge_rss.sh LOTUS_EXECUTABLE [ROWS...]      (default: 10000 100000)
set -euo pipefail
lotus="${1:?usage: merge_rss.sh LOTUS_EXECUTABLE [ROWS...]}"
shift
counts=("$@")
[ ${#counts[@]} -gt 0 ] || counts=(10000 100000)
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
echo "| rows | shards | sweep.csv MB | merge wall s | merge CPU s | peak RSS MB |"
echo "|---|---|---|---|---|---|"
for n in "${counts[@]}"; do
  rm -rf "$work/s" "$work/out"
  /usr/bin/python3 - "$work/s" "$n" 16 << 'PY'
import hashlib, os, sqlite3, sys
root, n, shards = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
keys = [hashlib.sha256(f"case {i}".encode()).hexdigest() for i in range(n)]
all_keys = hashlib.sha256("".join(k + "\n" for k in keys).encode()).hexdigest()
header = "case,x,status," + ",".join(f"col{j}" for j in range(20))
for k in range(1, shards + 1):
    d = os.path.join(root, f"shard-{k}")
    os.makedirs(d)
    db = sqlite3.connect(os.path.join(d, "results.sqlite"))
    db.execute("PRAGMA journal_mode=WAL")
    db.execute("CREATE TABLE meta (name TEXT PRIMARY KEY, value TEXT NOT NULL)")
    db.execute("CREATE TABLE cases (key TEXT PRIMARY KEY, case_index INTEGER NOT NULL, payload BLOB NOT NULL)")
    meta = {"command": "sweep", "store_format": "1", "cases": str(n), "shard": f"{k}/{shards}",
            "keys_sha256": all_keys, "sweep.header": header, "version": "bench", "input": "bench"}
    db.executemany("INSERT INTO meta VALUES (?, ?)", meta.items())
    rows = []
    for i in range(k - 1, n, shards):
        line = f"{i},{i * 0.5},completed," + ",".join(f"{(i * 7919 + j) % 100003 / 7.0:.15g}" for j in range(20))
        line = (line + "," + "x" * max(0, 500 - len(line) - 1))[:500]
        rows.append((keys[i], i, ("1\n" + line).encode()))
    rows.reverse()  # stored out of case order, as parallel cases finish
    db.executemany("INSERT INTO cases VALUES (?, ?, ?)", rows)
    db.commit()
    db.execute("PRAGMA wal_checkpoint(TRUNCATE)")
    db.close()
PY
  /usr/bin/time -v -o "$work/time" "$lotus" merge "$work/out" "$work"/s/shard-* > /dev/null
  wall=$(awk -F': ' '/Elapsed \(wall clock\)/ { n = split($2, t, ":"); s = 0; for (i = 1; i <= n; i++) s = s * 60 + t[i]; print s }' "$work/time")
  cpu=$(awk -F': ' '/User time|System time/ { s += $2 } END { printf "%.2f", s }' "$work/time")
  rss=$(awk -F': ' '/Maximum resident set size/ { printf "%.1f", $2 / 1024 }' "$work/time")
  csv=$(awk -v b="$(stat -c %s "$work/out/sweep.csv")" 'BEGIN { printf "%.1f", b / 1e6 }')
  echo "| $n | 16 | $csv | $wall | $cpu | $rss |"
done
