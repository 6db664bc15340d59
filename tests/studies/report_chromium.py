#!/usr/bin/python3
"""ctest report_chromium: `lotus report` pages rendered by headless Chromium (Debian's chromium).

    report_chromium.py LOTUS_EXECUTABLE SOURCE_DIR WORK_DIR

Writes the page of results/debris_chase (the main job's folder, as committed) and of a pareto
folder that `lotus pareto` writes here (small NSGA-II: results/pareto as committed has no
manifest.json), loads each in headless Chromium (--dump-dom) and checks the rendered DOM against the
folder's own files:
  - every PNG of the folder is one <img> whose data: URI decodes to that file's bytes;
  - every CSV has a table whose data-rows is the file's row count (csv module), with
    min(rows, 50) rows in its body; every Markdown file is rendered with as many tables as it has;
  - every front or sweep CSV got its SVG scatter with one point per row;
  - the scenario text is shown when its SHA-256 is the manifest's, and said to be changed otherwise;
  - the script ran (body data-ready), the page's error element is empty, and Chromium's console
    log (--enable-logging=stderr) holds no CONSOLE line at all (the page logs nothing itself).
A page that records an error is also checked to be caught (the check can fail). Nothing is skipped:
without chromium the test fails and says how to install it.
"""
import base64
import csv
import hashlib
import html.parser
import io
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

FAILURES = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        FAILURES.append(what)


def find_chromium():
    for name in ("chromium", "chromium-browser"):
        p = shutil.which(name)
        if p:
            return p
    return None


def render(chromium, page, work, fragment=""):
    """Chromium's DOM after the load (and the page's script) and its stderr log."""
    profile = tempfile.mkdtemp(prefix="chromium-profile-", dir=work)
    cmd = [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
           "--disable-background-networking", "--disable-component-update", "--disable-sync",
           "--disable-dev-shm-usage", "--user-data-dir=" + profile, "--enable-logging=stderr", "--v=0",
           "--virtual-time-budget=5000", "--dump-dom", "file://" + os.path.abspath(page) + fragment]
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=180)
    shutil.rmtree(profile, ignore_errors=True)
    return r.returncode, r.stdout.decode("utf-8", "replace"), r.stderr.decode("utf-8", "replace")


class Dom(html.parser.HTMLParser):
    """The parts of the rendered page the checks need."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.imgs, self.tables, self.fronts, self.docs, self.ids, self.links = [], [], [], [], set(), []
        self.inputs = []
        self.errors_text = None
        self.ready = False
        self.stack = []  # open elements that collect: ('table', rec) ('front', rec) ('doc', rec) ...

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        if tag == "body":
            self.ready = a.get("data-ready") == "true"
        if tag == "img":
            self.imgs.append(a)
        if tag == "a" and a.get("href", "").startswith("#"):
            self.links.append(a["href"][1:])
        for kind, rec in self.stack:
            if kind == "table" and tag == "tr" and rec["in_body"]:
                rec["body_rows"] += 1
            if kind == "table" and tag == "tbody":
                rec["in_body"] = True
            if kind == "front" and tag == "circle" and "pt" in a.get("class", "").split():
                rec["circles"] += 1
            if kind == "doc" and tag == "table":
                rec["tables"] += 1
        if tag == "table" and "data" in a.get("class", "").split():
            rec = {"file": a.get("data-file"), "rows": a.get("data-rows"), "body_rows": 0, "in_body": False}
            self.tables.append(rec)
            self.stack.append(("table", rec))
        elif tag == "div" and "front" in a.get("class", "").split():
            rec = {"file": a.get("data-file"), "rows": a.get("data-rows"), "points": a.get("data-points"),
                   "built": a.get("data-built"), "circles": 0, "depth": 0}
            self.fronts.append(rec)
            self.stack.append(("front", rec))
        elif tag == "div" and "doc" in a.get("class", "").split() and a.get("data-file"):
            rec = {"file": a.get("data-file"), "tables": 0, "depth": 0}
            self.docs.append(rec)
            self.stack.append(("doc", rec))
        elif tag == "pre" and a.get("id") == "lotus-errors":
            self.errors_text = ""
            self.stack.append(("errors", None))
        elif tag == "pre" and "input" in a.get("class", "").split():
            rec = {"file": a.get("data-file"), "text": ""}
            self.inputs.append(rec)
            self.stack.append(("input", rec))
        elif tag == "div":
            for kind, rec in self.stack:
                if kind in ("front", "doc"):
                    rec["depth"] += 1
        elif tag in ("svg", "circle", "g", "line", "text", "rect", "path"):
            pass

    def handle_endtag(self, tag):
        if not self.stack:
            return
        kind, rec = self.stack[-1]
        if kind == "table" and tag == "table":
            self.stack.pop()
        elif kind in ("front", "doc") and tag == "div":
            if rec["depth"] == 0:
                self.stack.pop()
            else:
                rec["depth"] -= 1
        elif kind == "front" and tag == "div":
            pass
        elif kind in ("errors", "input") and tag == "pre":
            self.stack.pop()
        elif tag == "div":
            for k, r in self.stack:
                if k in ("front", "doc") and r["depth"] > 0:
                    r["depth"] -= 1

    def handle_data(self, data):
        if self.stack and self.stack[-1][0] == "errors":
            self.errors_text += data
        if self.stack and self.stack[-1][0] == "input":
            self.stack[-1][1]["text"] += data


class Tips(html.parser.HTMLParser):
    """The tooltip of each front (div.tip), as (column, value) pairs, in page order."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.tips, self.depth, self.cell, self.pair = [], 0, None, []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if self.depth:
            if tag == "div":
                self.depth += 1
            if tag in ("th", "td"):
                self.cell = ""
        elif tag == "div" and "tip" in a.get("class", "").split():
            self.depth = 1
            self.tips.append([])

    def handle_endtag(self, tag):
        if not self.depth:
            return
        if tag in ("th", "td") and self.cell is not None:
            self.pair.append(self.cell)
            self.cell = None
            if len(self.pair) == 2:
                self.tips[-1].append(tuple(self.pair))
                self.pair = []
        if tag == "div":
            self.depth -= 1

    def handle_data(self, data):
        if self.cell is not None:
            self.cell += data


def folder_files(folder, skip):
    """The folder's files as `lotus report` walks them: hidden ones left out, 3 levels of sub-folders."""
    out = []
    for root, dirs, files in os.walk(folder):
        rel_root = os.path.relpath(root, folder)
        depth = 0 if rel_root == "." else rel_root.count(os.sep) + 1
        dirs[:] = [d for d in dirs if not d.startswith(".") and depth < 3]
        for f in files:
            if f.startswith("."):
                continue
            p = os.path.join(root, f)
            if os.path.abspath(p) == os.path.abspath(skip):
                continue
            out.append(os.path.relpath(p, folder).replace(os.sep, "/"))
    return sorted(out)


def is_front(rel):
    name = os.path.basename(rel).lower()
    if not name.endswith(".csv"):
        return False
    stem = name[:-4]
    return stem.startswith("front") or stem.startswith("eps_") or "sweep" in stem or stem == "cases"


MD_SEPARATOR = re.compile(r"^\s*\|?\s*:?-+:?\s*(\|\s*:?-+:?\s*)*\|?\s*$")


def md_table_count(text):
    lines = text.splitlines()
    return sum(1 for i in range(1, len(lines))
               if MD_SEPARATOR.match(lines[i]) and "|" in lines[i] and lines[i - 1].strip().startswith("|"))


def check_page(lotus, chromium, folder, page, work, label, source):
    r = subprocess.run([lotus, "report", folder, "--out", page, "--overwrite", "--json"], stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE, timeout=300)
    check(r.returncode == 0, f"{label}: lotus report exits 0 (got {r.returncode}: {r.stderr.decode()[-400:]})")
    if r.returncode != 0:
        return
    facts = json.loads(r.stdout)
    size = os.path.getsize(page)
    print(f"{label}: page {size} bytes; {len(facts['figures'])} figures, {len(facts['tables'])} tables, "
          f"{len(facts['fronts'])} fronts, {len(facts['documents'])} documents")
    with open(page, encoding="utf-8") as f:
        raw = f.read()
    check(not re.search(r'\b(src|href)\s*=\s*"(https?:)?//', raw), f"{label}: the page loads nothing from the network")
    rc, dom_text, log = render(chromium, page, work)
    check(rc == 0, f"{label}: chromium exits 0" + ("" if rc == 0 else f" (got {rc}; {log[-800:]})"))
    dom = Dom()
    dom.feed(dom_text)
    check(dom.ready, f"{label}: the page's script ran (body data-ready)")
    check(dom.errors_text == "", f"{label}: the error element exists and is empty ({dom.errors_text!r})")
    console = [l for l in log.splitlines() if ":CONSOLE" in l]
    check(not console, f"{label}: no console message in chromium's log ({console[:3]})")

    files = folder_files(folder, page)
    pngs = [f for f in files if f.lower().endswith(".png")]
    check(len(dom.imgs) == len(pngs), f"{label}: {len(pngs)} PNG files, {len(dom.imgs)} <img> in the DOM")
    by_file = {}
    for img in dom.imgs:
        by_file.setdefault(img.get("data-file"), []).append(img)
    for rel in pngs:
        imgs = by_file.get(rel, [])
        ok = len(imgs) == 1 and imgs[0].get("src", "").startswith("data:image/png;base64,")
        if ok:
            with open(os.path.join(folder, rel), "rb") as f:
                ok = base64.b64decode(imgs[0]["src"].split(",", 1)[1], validate=True) == f.read()
        check(ok, f"{label}: {rel} is one <img> whose data: URI decodes to the file's bytes")

    csvs = [f for f in files if f.lower().endswith(".csv")]
    tables = {t["file"]: t for t in dom.tables}
    check(len(dom.tables) == len(csvs), f"{label}: {len(csvs)} CSV files, {len(dom.tables)} CSV tables")
    for rel in csvs:
        with open(os.path.join(folder, rel), newline="", encoding="utf-8", errors="replace") as f:
            rows = [r for r in csv.reader(f) if r]
        n = len(rows) - 1
        t = tables.get(rel)
        check(t is not None and t["rows"] == str(n) and t["body_rows"] == min(n, 50),
              f"{label}: {rel}: table of {n} rows, {min(n, 50)} shown "
              f"(DOM: {None if t is None else (t['rows'], t['body_rows'])})")
        if is_front(rel):
            fr = [x for x in dom.fronts if x["file"] == rel]
            check(len(fr) == 1 and fr[0]["built"] == "true" and fr[0]["circles"] == n and fr[0]["points"] == str(n),
                  f"{label}: {rel}: interactive front with one SVG point per row ({n}; DOM: "
                  f"{[(x['circles'], x['points']) for x in fr]})")

    # Hover: the pointer on each front's first point shows that row's every column.
    rc, hover_text, log = render(chromium, page, work, "#lotus-hover-first-point")
    tips = Tips()
    tips.feed(hover_text)
    fronts = [x["file"] for x in dom.fronts]
    check(rc == 0 and len(tips.tips) == len(fronts), f"{label}: one tooltip per front ({len(tips.tips)})")
    for rel, tip in zip(fronts, tips.tips):
        with open(os.path.join(folder, rel), newline="", encoding="utf-8", errors="replace") as f:
            rows = [r for r in csv.reader(f) if r]
        want = list(zip(rows[0], rows[1]))
        check(tip == want, f"{label}: {rel}: hovering the first point shows its row's {len(want)} columns "
                           f"({tip[:3]}... against {want[:3]}...)")
    console = [l for l in log.splitlines() if ":CONSOLE" in l]
    check(not console, f"{label}: no console message while hovering ({console[:3]})")

    docs = {d["file"]: d for d in dom.docs}
    for rel in (f for f in files if f.lower().endswith(".md") and f != "README.md"):
        with open(os.path.join(folder, rel), encoding="utf-8") as f:
            want = md_table_count(f.read())
        d = docs.get(rel)
        check(d is not None and d["tables"] == want,
              f"{label}: {rel} rendered with its {want} tables (DOM: {None if d is None else d['tables']})")

    missing_targets = [l for l in dom.links if l not in dom.ids]
    check(dom.links and not missing_targets, f"{label}: every table-of-contents link has its section ({missing_targets})")

    with open(os.path.join(folder, "manifest.json"), encoding="utf-8") as f:
        manifest = json.load(f)
    for inp in manifest.get("inputs", []):
        path = os.path.join(source, inp["file"])
        same = os.path.isfile(path) and hashlib.sha256(open(path, "rb").read()).hexdigest() == inp["sha256"]
        shown = [x for x in dom.inputs if x["file"] == inp["file"]]
        if same:
            with open(path, encoding="utf-8") as f:
                text = f.read()
            check(len(shown) == 1 and shown[0]["text"] == text,
                  f"{label}: input {inp['file']} shown whole (its SHA-256 is the manifest's)")
        else:
            check(not shown and inp["file"] in (facts["inputs_changed"] + facts["inputs_missing"]),
                  f"{label}: input {inp['file']} differs from the manifest's hash: not shown, said so")


def main():
    if len(sys.argv) != 4:
        print("usage: report_chromium.py LOTUS_EXECUTABLE SOURCE_DIR WORK_DIR")
        return 2
    lotus, source, work = sys.argv[1], os.path.abspath(sys.argv[2]), os.path.abspath(sys.argv[3])
    chromium = find_chromium()
    if chromium is None:
        print("report_chromium: FAIL: no chromium on the PATH; install Debian's package: apt-get install -y chromium "
              "(.ci/install lists it)")
        return 1
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    print("chromium:", subprocess.run([chromium, "--version"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                      timeout=60).stdout.decode().strip())

    # The check can fail: a page whose script throws is caught by the error element.
    bad = os.path.join(work, "throws.html")
    with open(bad, "w", encoding="utf-8") as f:
        f.write('<!DOCTYPE html><html><body><pre id="lotus-errors" hidden></pre><script>'
                "window.onerror=function(m){document.getElementById('lotus-errors').textContent+=m;};"
                "</script><script>undefined_function_of_the_test();</script></body></html>")
    rc, dom_text, log = render(chromium, bad, work)
    dom = Dom()
    dom.feed(dom_text)
    check(rc == 0 and dom.errors_text and "undefined_function_of_the_test" in dom.errors_text,
          f"a throwing page is caught by the error element ({dom.errors_text!r})")
    check(any(":CONSOLE" in l for l in log.splitlines()),
          "a throwing page shows up as a CONSOLE line in chromium's log (so the log check can fail)")

    check_page(lotus, chromium, os.path.join(source, "results", "debris_chase"), os.path.join(work, "debris_chase.html"),
               work, "debris_chase", source)

    # A pareto folder with its manifest: a small run of `lotus pareto` (two laws, fronts and
    # epsilon-constraint points, the figure drawn by the command's plot step).
    pareto = os.path.join(work, "pareto")
    r = subprocess.run([lotus, "pareto", os.path.join(source, "studies", "scenarios", "debris_chase.toml"), "--out",
                        pareto, "--population", "8", "--generations", "1", "--eps-points", "1", "--eps-evaluations",
                        "3", "--forces", "two-body", "--threads", "2", "--quiet"], cwd=source,
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=400)
    print(r.stdout.decode()[-1500:])
    check(r.returncode in (0, 1) and os.path.isfile(os.path.join(pareto, "manifest.json")),
          f"lotus pareto wrote a folder with its manifest (exit {r.returncode})")
    if os.path.isfile(os.path.join(pareto, "manifest.json")):
        check_page(lotus, chromium, pareto, os.path.join(work, "pareto.html"), work, "pareto", source)

    # A folder without a manifest is refused with exit 2, naming it.
    bare = os.path.join(work, "no_manifest")
    os.makedirs(bare)
    with open(os.path.join(bare, "front_dag.csv"), "w", encoding="utf-8") as f:
        f.write("tof_days,propellant_kg\n1,2\n")
    r = subprocess.run([lotus, "report", bare], stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=60)
    check(r.returncode == 2 and b"manifest.json" in r.stderr, f"no manifest: exit 2 naming manifest.json "
                                                              f"({r.returncode}: {r.stderr.decode().strip()})")
    r = subprocess.run([lotus, "completion", "bash"], stdout=subprocess.PIPE, timeout=60)
    check(re.search(rb"commands=\"[^\"]*\breport\b", r.stdout) is not None, "lotus completion bash knows `report`")

    if FAILURES:
        print(f"report_chromium: FAIL: {len(FAILURES)} checks failed")
        return 1
    print("report_chromium: all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
