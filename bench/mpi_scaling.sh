#!/bin/bash
# MPI scaling of `lotus sweep --mpi` (studies/store/README.md, "MPI"): 1 rank against 2 ranks on
# a 1,024-case sweep whose cases differ in cost, one thread per rank, each run timed by
# /usr/bin/time (wall, and user + sys CPU of mpirun and every rank), the load average printed
# before each run (other work on the machine shows there), the runs interleaved (1, 2, 1, 2, ...)
# so that both see the same load, and every run's sweep.csv compared with the first's.
#   bash bench/mpi_scaling.sh BUILD_DIR [REPEATS]      (default 3 repeats)
# The sweep: the reference scenario's transfer phase (studies/scenarios/debris_chase.toml up to
# its chase phase, impulsive, alternatives off) with the medium preset (GGM05S 20 x 20, IERS EOP),
# thruster Isp x chaser propellant, 32 x 32 levels; propellant <= 0 (7 of the 32 levels) is an
# input error that ends the case in microseconds, the others fly (a few ms each).
set -euo pipefail
build="${1:?usage: mpi_scaling.sh BUILD_DIR [REPEATS]}"
repeats="${2:-3}"
src="$(cd "$(dirname "$0")/.." && pwd)"
lotus="$build/studies/lotus"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
# The scenario up to (not including) the chase phase, and its [output].
awk '/^\[\[phase\]\]/ { n++ } n == 2 { exit } { print }' "$src/studies/scenarios/debris_chase.toml" > "$work/transfer.toml"
printf '\n[output]\nsample_s = 60.0\n' >> "$work/transfer.toml"
isp=$(/usr/bin/python3 -c 'print(", ".join(f"{150 + 50 * k:.1f}" for k in range(32)))')
prop=$(/usr/bin/python3 -c 'print(", ".join(f"{-0.30 + 0.05 * k:.2f}" for k in range(32)))')
cat > "$work/sweep.toml" << TOML
scenario = "transfer.toml"
design = "full-factorial"
forces = "medium"
[[parameter]]
path = "thruster.isp_s"
values = [$isp]
[[parameter]]
path = "chaser.propellant_kg"
values = [$prop]
TOML
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl_vader_single_copy_mechanism=none
echo "| ranks | load average (1 min) | wall s | CPU s | cases |"
echo "|---|---|---|---|---|"
for r in $(seq 1 "$repeats"); do
  for n in 1 2; do
    out="$work/out-$n-$r"
    load=$(cut -d' ' -f1 /proc/loadavg)
    /usr/bin/time -f '%e %U %S' -o "$work/time" mpirun -n "$n" --oversubscribe "$lotus" sweep "$work/sweep.toml" \
      --out "$out" --threads 1 --quiet --mpi > "$work/log" 2>&1 || [ $? -eq 1 ] ||
      { cat "$work/log"; exit 1; }
    read -r wall user sys < <(tail -n 1 "$work/time")
    cpu=$(awk -v u="$user" -v s="$sys" 'BEGIN { printf "%.2f", u + s }')
    echo "| $n | $load | $wall | $cpu | $(($(wc -l < "$out/sweep.csv") - 1)) |"
    [ -f "$work/ref.csv" ] || cp "$out/sweep.csv" "$work/ref.csv"
    cmp -s "$work/ref.csv" "$out/sweep.csv" || { echo "mpi_scaling: sweep.csv of $n ranks differs"; exit 1; }
    rm -rf "$out"
  done
done
