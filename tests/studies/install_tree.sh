#!/bin/bash
# cmake --install BUILD --prefix P into a temporary prefix, then, from a folder outside the source
# tree and without $LOTUS_DATA_DIR: P/bin/lotus --version; a one-hour `lotus propagate` with the
# medium preset (GGM05S and the EOP table: data files), which must read them from
# P/share/lotus/data; and the Python module imported from P (PYTHONPATH) with Debian's python3,
# turning a TLE into a GCRF state (SGP4 and the EOP table).
# Usage: install_tree.sh BUILD_DIR PYTHON
set -euo pipefail
build=$1
python=${2:-/usr/bin/python3}
work=$(mktemp -d /tmp/lotus_install_test.XXXXXX)
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix
unset LOTUS_DATA_DIR LOTUS_SCRIPTS_DIR
cmake --install "$build" --prefix "$prefix" > "$work/install.log"
echo "installed into $prefix: $(wc -l < "$work/install.log") lines of cmake --install"
fail=0
check() {  # check WHAT CONDITION...
  local what=$1
  shift
  if "$@"; then echo "ok: $what"; else echo "FAIL: $what"; fail=1; fi
}
check "bin/lotus" test -x "$prefix/bin/lotus"
check "share/lotus/data/gravity/GGM05S.gfc" test -f "$prefix/share/lotus/data/gravity/GGM05S.gfc"
check "share/lotus/studies/report/plot_mission.py" test -f "$prefix/share/lotus/studies/report/plot_mission.py"
cd "$work"
version=$("$prefix/bin/lotus" --version)
echo "lotus --version: $version"
check "--version prints a version" test -n "$version"
json=$("$prefix/bin/lotus" propagate --forces medium --duration-s 3600 --json)
data=$(printf '%s' "$json" | "$python" -c 'import json, sys; j = json.load(sys.stdin); print(j["data_dir"], j["outcome"])')
echo "lotus propagate --forces medium: data_dir, outcome = $data"
check "the installed data folder is read" test "$data" = "$prefix/share/lotus/data time_limit"
site=$(ls -d "$prefix"/lib/python3/dist-packages)
py=$(PYTHONPATH="$site" "$python" -c '
import lotus, os
l1 = "1 00005U 58002B   00179.78495062  .00000023  00000-0  28098-4 0  4753"
l2 = "2 00005  34.2682 348.7242 1859667 331.7664  19.3264 10.82419157413667"
s = lotus.tle_state(l1 + "\n" + l2 + "\n", "2000-06-27T18:50:19.733568")
print(os.path.dirname(lotus.__file__), "%.3f" % (sum(x * x for x in list(s["state"])[:3]) ** 0.5))')
echo "python3 -c 'import lotus': $py"
# |r| of satellite 00005 at its epoch: |(7022.46529266, -1400.08296755, 0.03995155)| = 7160.674 km
# (Vallado et al. 2006, t = 0; a rotation to GCRF keeps the norm)
check "the module is the installed one, and SGP4 + EOP work" test "$py" = "$site/lotus 7160.674"
exit $fail
