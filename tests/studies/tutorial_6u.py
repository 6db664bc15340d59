#!/usr/bin/env python3
"""docs/tutorial_6u.md cannot drift from the files and the commands it shows.

1. The ```toml blocks after a "<!-- part of FILE -->" line, put together in order, are FILE
   exactly (studies/scenarios/cubesat_6u_raise.toml, studies/scenarios/cubesat_6u_thrust_sweep.toml).
2. Every line of every ```sh block is run as the tutorial shows it, from a fresh folder laid out
   like the repository root (build/studies/lotus -> the built binary, studies -> the sources), so
   that its outputs land in that folder, and exits as the tutorial says: "# exit N" at the end of
   the line, else 0. The results folders the commands name (--out DIR) must then hold
   manifest.json and summary.json (run, pareto) or sweep.csv (sweep).

Usage: tutorial_6u.py LOTUS_BINARY SOURCE_DIR WORK_DIR
"""
import os
import re
import shlex
import shutil
import subprocess
import sys


def main():
    lotus, source, work = sys.argv[1], sys.argv[2], sys.argv[3]
    text = open(os.path.join(source, "docs", "tutorial_6u.md"), encoding="utf-8").read()
    failures = []

    # 1. the file parts
    parts = {}
    for m in re.finditer(r"<!-- part of (\S+) -->\n```toml\n(.*?)```", text, re.S):
        parts.setdefault(m.group(1), []).append(m.group(2))
    if not parts:
        failures.append("no '<!-- part of FILE -->' toml blocks in the tutorial")
    for rel, chunks in parts.items():
        want = open(os.path.join(source, rel), encoding="utf-8").read()
        got = "".join(chunks)
        same = got == want
        print(f"{rel}: {len(chunks)} parts, {len(got)} characters, {'equal' if same else 'DIFFERENT'} to the file")
        if not same:
            gl, wl = got.splitlines(), want.splitlines()
            for k in range(max(len(gl), len(wl))):
                a = gl[k] if k < len(gl) else "<end>"
                b = wl[k] if k < len(wl) else "<end>"
                if a != b:
                    failures.append(f"{rel} line {k + 1}: tutorial {a!r}, file {b!r}")
                    break

    # 2. the commands
    commands = []
    for block in re.findall(r"```sh\n(.*?)```", text, re.S):
        for line in block.splitlines():
            if line.strip():
                commands.append(line)
    if len(commands) < 3:
        failures.append(f"expected the run, pareto and sweep commands, found {len(commands)}")
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(os.path.join(work, "build", "studies"))
    os.symlink(os.path.abspath(lotus), os.path.join(work, "build", "studies", "lotus"))
    os.symlink(os.path.join(source, "studies"), os.path.join(work, "studies"))
    for line in commands:
        m = re.search(r"#\s*exit\s+(\d+)\s*$", line)
        expected = int(m.group(1)) if m else 0
        cmd = line[: m.start()].strip() if m else line.strip()
        argv = shlex.split(cmd)
        r = subprocess.run(argv, cwd=work, capture_output=True, text=True)
        print(f"$ {cmd}\n  exit {r.returncode} (tutorial: {expected})")
        tail = "\n".join((r.stdout + r.stderr).splitlines()[-6:])
        print("  " + tail.replace("\n", "\n  "))
        if r.returncode != expected:
            failures.append(f"'{cmd}' exited {r.returncode}, the tutorial says {expected}:\n{r.stderr[-2000:]}")
            continue
        if "--out" in argv:
            out = os.path.join(work, argv[argv.index("--out") + 1])
            if not os.path.isfile(os.path.join(out, "manifest.json")):
                failures.append(f"'{cmd}': manifest.json missing in {out}")
            if not any(os.path.isfile(os.path.join(out, f)) for f in ("summary.json", "sweep.csv")):
                failures.append(f"'{cmd}': neither summary.json nor sweep.csv in {out}")
    for f in failures:
        print("FAIL: " + f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
