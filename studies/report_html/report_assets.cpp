// The style sheet and the script of a `lotus report` page, inlined into every page so that it
// works offline (no CDN, no fetch). The script is plain ES2017 with no library: it records any
// error into #lotus-errors (the headless-Chromium test reads it), draws each front CSV as an SVG
// scatter with axis selectors and shows a row's every column when the pointer is on its point.
#include "studies/report_html/report_assets.hpp"

namespace lotus::studies::report_html {

const char* report_css() {
  return R"CSS(
:root { --ink: #1d2433; --muted: #5b6577; --line: #d9dee7; --band: #14233c; --accent: #2f6fd6;
        --soft: #f4f6fa; --ok: #1f7a3f; --bad: #b3261e; --warn: #8a5a00; }
* { box-sizing: border-box; }
body { margin: 0; font: 15px/1.5 "DejaVu Sans", "Segoe UI", Helvetica, Arial, sans-serif; color: var(--ink);
       background: #fff; }
header.top { background: var(--band); color: #fff; padding: 22px 40px 18px; }
header.top h1 { margin: 0 0 4px; font-size: 26px; font-weight: 600; letter-spacing: 0.2px; }
header.top .sub { color: #c5cfdf; font-size: 14px; }
header.top .badges { margin-top: 10px; }
.badge { display: inline-block; padding: 2px 10px; margin: 2px 6px 2px 0; border-radius: 12px; font-size: 13px;
         background: #e8ecf3; color: var(--ink); }
header.top .badge { background: #2a3b5a; color: #fff; }
.badge.ok { background: var(--ok) !important; color: #fff !important; }
.badge.bad { background: var(--bad) !important; color: #fff !important; }
.badge.warn { background: #f2c14e !important; color: #2b1d00 !important; }
main { max-width: 1180px; margin: 0 auto; padding: 10px 40px 60px; }
nav.toc { border: 1px solid var(--line); background: var(--soft); border-radius: 6px; padding: 10px 18px;
          margin: 18px 0 8px; }
nav.toc h2 { font-size: 14px; margin: 0 0 4px; text-transform: uppercase; letter-spacing: 1px; color: var(--muted);
             border: 0; padding: 0; }
nav.toc ol { margin: 0; padding-left: 20px; columns: 2; }
nav.toc a { color: var(--accent); text-decoration: none; }
section { margin-top: 26px; }
section > h2 { font-size: 21px; border-bottom: 2px solid var(--line); padding-bottom: 4px; margin: 0 0 12px; }
h3 { font-size: 17px; margin: 18px 0 6px; }
h4, h5, h6 { font-size: 15px; margin: 14px 0 4px; }
p.note, p.more, .muted { color: var(--muted); font-size: 13px; }
.cards { display: grid; grid-template-columns: repeat(auto-fill, minmax(200px, 1fr)); gap: 10px; margin: 8px 0 14px; }
.card { border: 1px solid var(--line); border-left: 4px solid var(--accent); border-radius: 4px; padding: 6px 10px;
        background: #fff; }
.card .k { font-size: 12px; color: var(--muted); word-break: break-all; }
.card .v { font-size: 17px; font-weight: 600; word-break: break-word; }
.card .v.s { font-size: 13.5px; font-weight: 500; word-break: break-all; }
.table-wrap { overflow-x: auto; margin: 6px 0 4px; max-width: 100%; }
.table-wrap.csv { max-height: 560px; overflow: auto; border: 1px solid var(--line); }
.table-wrap.csv table { border: 0; }
.table-wrap.csv th { position: sticky; top: 0; z-index: 1; }
table.data td { white-space: nowrap; }
table { border-collapse: collapse; font-size: 13px; }
caption { text-align: left; font-weight: 600; padding: 4px 0; color: var(--ink); }
th, td { border: 1px solid var(--line); padding: 3px 8px; vertical-align: top; }
th { background: var(--soft); text-align: left; white-space: nowrap; }
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
td.center, th.center { text-align: center; }
tbody tr:nth-child(even) { background: #fafbfd; }
table.kv th { width: 200px; }
td.good { color: var(--ok); font-weight: 600; }
td.badv { color: var(--bad); font-weight: 600; }
code { font-family: "DejaVu Sans Mono", Menlo, Consolas, monospace; font-size: 12.5px; background: var(--soft);
       padding: 0 3px; border-radius: 3px; }
pre { font-family: "DejaVu Sans Mono", Menlo, Consolas, monospace; font-size: 12px; background: var(--soft);
      border: 1px solid var(--line); border-radius: 4px; padding: 8px 10px; overflow: auto; max-height: 520px; }
pre code { background: none; padding: 0; }
pre .hl { background: #fff2b3; font-weight: 600; }
.figs { display: grid; grid-template-columns: repeat(2, minmax(0, 1fr)); gap: 16px; }
figure { margin: 0; border: 1px solid var(--line); border-radius: 4px; padding: 6px; background: #fff; }
figure img { width: 100%; height: auto; display: block; }
figcaption { font-size: 13px; color: var(--muted); padding-top: 4px; }
figcaption b { color: var(--ink); }
.doc { border-left: 3px solid var(--line); padding-left: 14px; }
details { margin: 6px 0; }
summary { cursor: pointer; color: var(--accent); }
.front { border: 1px solid var(--line); border-radius: 4px; padding: 8px 10px; margin: 10px 0; position: relative; }
.front .controls { font-size: 13px; margin-bottom: 4px; }
.front .controls select { margin: 0 10px 0 4px; font-size: 13px; }
.front svg { display: block; width: 100%; max-width: 980px; height: auto; background: #fff; }
.front svg .axis line, .front svg .axis path { stroke: #8a93a3; }
.front svg .grid line { stroke: #eceff4; }
.front svg text { font-size: 11px; fill: #3c4556; }
.front svg .pt { stroke: #fff; stroke-width: 0.8; cursor: pointer; }
.front svg .pt.on { stroke: #000; stroke-width: 2; }
.front .legend { font-size: 12px; color: var(--muted); }
.front .legend span.sw { display: inline-block; width: 10px; height: 10px; border-radius: 5px; margin: 0 4px 0 10px; }
.tip { position: absolute; z-index: 5; pointer-events: none; background: #fff; border: 1px solid #8a93a3;
       box-shadow: 0 2px 8px rgba(0,0,0,0.18); border-radius: 4px; padding: 4px 6px; font-size: 12px; display: none;
       max-width: 420px; }
.tip table { font-size: 11.5px; }
.tip th, .tip td { padding: 1px 5px; }
#lotus-errors { display: none; }
footer { color: var(--muted); font-size: 12px; border-top: 1px solid var(--line); margin-top: 40px; padding-top: 8px; }
)CSS";
}

const char* report_js() {
  return R"JS(
(function () {
  'use strict';
  // Every error of this page, recorded where a test can read it (the element stays hidden).
  function record(msg) {
    var el = document.getElementById('lotus-errors');
    if (el) el.textContent += msg + '\n';
  }
  window.onerror = function (message, source, line, col) {
    record(String(message) + ' (' + String(source) + ':' + String(line) + ':' + String(col) + ')');
    return false;
  };
  window.addEventListener('unhandledrejection', function (e) { record('unhandled rejection: ' + String(e.reason)); });

  var SVGNS = 'http://www.w3.org/2000/svg';
  var PALETTE = ['#2f6fd6', '#d9480f', '#2b8a3e', '#7048e8', '#c2255c', '#0b7285', '#e67700', '#495057'];

  function svg(tag, attrs, parent) {
    var e = document.createElementNS(SVGNS, tag);
    for (var k in attrs) if (Object.prototype.hasOwnProperty.call(attrs, k)) e.setAttribute(k, String(attrs[k]));
    if (parent) parent.appendChild(e);
    return e;
  }
  function num(s) {
    if (typeof s !== 'string' || s.trim() === '') return NaN;
    var v = Number(s);
    return isFinite(v) ? v : NaN;
  }
  // Round tick steps (1, 2, 5 x 10^k) for about n ticks over [lo, hi].
  function ticks(lo, hi, n) {
    if (!(hi > lo)) { return [lo]; }
    var raw = (hi - lo) / n, mag = Math.pow(10, Math.floor(Math.log10(raw))), f = raw / mag;
    var step = (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * mag, out = [];
    for (var t = Math.ceil(lo / step) * step; t <= hi + step * 1e-9; t += step) out.push(Math.abs(t) < step * 1e-9 ? 0 : t);
    return out;
  }
  function fmt(v) {
    if (v === 0) return '0';
    var a = Math.abs(v);
    if (a >= 1e5 || a < 1e-3) return v.toExponential(2);
    return String(Number(v.toPrecision(4)));
  }
  function range(vals) {
    var lo = Infinity, hi = -Infinity;
    vals.forEach(function (v) { if (!isNaN(v)) { if (v < lo) lo = v; if (v > hi) hi = v; } });
    if (lo === Infinity) { lo = 0; hi = 1; }
    if (lo === hi) { var d = lo === 0 ? 1 : Math.abs(lo) * 0.05; lo -= d; hi += d; }
    var pad = (hi - lo) * 0.04;
    return [lo - pad, hi + pad];
  }

  function buildFront(box) {
    var src = document.getElementById(box.getAttribute('data-source'));
    var data = JSON.parse(src.textContent);
    var cols = data.columns, rows = data.rows, numeric = data.numeric;
    var W = 760, H = 430, L = 70, R = 16, T = 14, B = 48;
    var controls = document.createElement('div');
    controls.className = 'controls';
    function selector(label, initial) {
      var lab = document.createElement('label');
      lab.textContent = label;
      var sel = document.createElement('select');
      numeric.forEach(function (k) {
        var o = document.createElement('option');
        o.value = String(k);
        o.textContent = cols[k];
        if (k === initial) o.selected = true;
        sel.appendChild(o);
      });
      lab.appendChild(sel);
      controls.appendChild(lab);
      return sel;
    }
    var sx = selector('x ', data.x), sy = selector('y ', data.y);
    box.appendChild(controls);
    var plot = svg('svg', { viewBox: '0 0 ' + W + ' ' + H, width: W, height: H, 'class': 'scatter',
                            'data-file': data.file, role: 'img' }, box);
    var legend = document.createElement('div');
    legend.className = 'legend';
    box.appendChild(legend);
    var tip = document.createElement('div');
    tip.className = 'tip';
    box.appendChild(tip);

    var groups = [], colorOf = {};
    if (data.color >= 0) {
      rows.forEach(function (r) {
        var g = r[data.color] || '';
        if (!Object.prototype.hasOwnProperty.call(colorOf, g)) { colorOf[g] = PALETTE[groups.length % PALETTE.length]; groups.push(g); }
      });
      legend.appendChild(document.createTextNode(cols[data.color] + ':'));
      groups.forEach(function (g) {
        var sw = document.createElement('span');
        sw.className = 'sw';
        sw.style.background = colorOf[g];
        legend.appendChild(sw);
        legend.appendChild(document.createTextNode(g === '' ? '(empty)' : g));
      });
    }

    function showTip(i, evt) {
      var t = document.createElement('table'), body = document.createElement('tbody');
      cols.forEach(function (c, k) {
        var tr = document.createElement('tr'), th = document.createElement('th'), td = document.createElement('td');
        th.textContent = c;
        td.textContent = rows[i][k] === undefined ? '' : rows[i][k];
        if (k === Number(sx.value) || k === Number(sy.value)) tr.style.fontWeight = '600';
        tr.appendChild(th); tr.appendChild(td); body.appendChild(tr);
      });
      t.appendChild(body);
      var head = document.createElement('div');
      head.textContent = data.file + ', row ' + String(i + 1);
      head.style.fontWeight = '600';
      tip.textContent = '';
      tip.appendChild(head);
      tip.appendChild(t);
      tip.style.display = 'block';
      // Beside the point (its box, not the pointer: the same place however the point was reached).
      var rect = box.getBoundingClientRect(), pr = evt.currentTarget.getBoundingClientRect();
      var x = pr.right - rect.left + 10, y = pr.top - rect.top - 10;
      if (x + tip.offsetWidth > rect.width) x = Math.max(0, pr.left - rect.left - tip.offsetWidth - 10);
      y = Math.max(0, Math.min(y, rect.height - tip.offsetHeight));
      tip.style.left = x + 'px';
      tip.style.top = y + 'px';
    }

    function draw() {
      while (plot.firstChild) plot.removeChild(plot.firstChild);
      var xi = Number(sx.value), yi = Number(sy.value);
      var xs = rows.map(function (r) { return num(r[xi]); }), ys = rows.map(function (r) { return num(r[yi]); });
      var xr = range(xs), yr = range(ys);
      function X(v) { return L + (v - xr[0]) / (xr[1] - xr[0]) * (W - L - R); }
      function Y(v) { return H - B - (v - yr[0]) / (yr[1] - yr[0]) * (H - T - B); }
      var grid = svg('g', { 'class': 'grid' }, plot), axis = svg('g', { 'class': 'axis' }, plot);
      ticks(xr[0], xr[1], 7).forEach(function (t) {
        svg('line', { x1: X(t), x2: X(t), y1: T, y2: H - B }, grid);
        svg('line', { x1: X(t), x2: X(t), y1: H - B, y2: H - B + 5 }, axis);
        svg('text', { x: X(t), y: H - B + 18, 'text-anchor': 'middle' }, axis).textContent = fmt(t);
      });
      ticks(yr[0], yr[1], 6).forEach(function (t) {
        svg('line', { x1: L, x2: W - R, y1: Y(t), y2: Y(t) }, grid);
        svg('line', { x1: L - 5, x2: L, y1: Y(t), y2: Y(t) }, axis);
        svg('text', { x: L - 8, y: Y(t) + 4, 'text-anchor': 'end' }, axis).textContent = fmt(t);
      });
      svg('line', { x1: L, x2: W - R, y1: H - B, y2: H - B }, axis);
      svg('line', { x1: L, x2: L, y1: T, y2: H - B }, axis);
      svg('text', { x: (L + W - R) / 2, y: H - 10, 'text-anchor': 'middle' }, axis).textContent = cols[xi];
      svg('text', { x: 14, y: (T + H - B) / 2, 'text-anchor': 'middle',
                    transform: 'rotate(-90 14 ' + ((T + H - B) / 2) + ')' }, axis).textContent = cols[yi];
      var pts = svg('g', { 'class': 'points' }, plot), drawn = 0;
      rows.forEach(function (r, i) {
        if (isNaN(xs[i]) || isNaN(ys[i])) return;
        var c = svg('circle', { cx: X(xs[i]).toFixed(2), cy: Y(ys[i]).toFixed(2), r: 4.2, 'class': 'pt', 'data-row': i,
                                fill: data.color >= 0 ? colorOf[r[data.color] || ''] : PALETTE[0], 'fill-opacity': 0.85 }, pts);
        c.addEventListener('mouseenter', function (e) { c.classList.add('on'); showTip(i, e); });
        c.addEventListener('mousemove', function (e) { showTip(i, e); });
        c.addEventListener('mouseleave', function () { c.classList.remove('on'); tip.style.display = 'none'; });
        drawn++;
      });
      plot.setAttribute('data-points', String(drawn));
      box.setAttribute('data-points', String(drawn));
      var note = box.querySelector('.drawn');
      if (note) note.textContent = drawn + ' of ' + rows.length + ' rows drawn' +
        (drawn < rows.length ? ' (the others have no number in ' + cols[xi] + ' or ' + cols[yi] + ')' : '') +
        '; hover a point to see its row.';
    }
    sx.addEventListener('change', draw);
    sy.addEventListener('change', draw);
    draw();
    box.setAttribute('data-built', 'true');
  }

  function init() {
    var boxes = document.querySelectorAll('div.front');
    for (var i = 0; i < boxes.length; i++) {
      try { buildFront(boxes[i]); } catch (e) { record('front ' + i + ': ' + String(e && e.stack ? e.stack : e)); }
    }
    // Test hook (tests/studies/report_chromium.py): with #lotus-hover-first-point in the address,
    // the pointer is put on the first point of each front, so a dumped DOM holds its tooltip.
    if (window.location.hash === '#lotus-hover-first-point') {
      for (var j = 0; j < boxes.length; j++) {
        var c = boxes[j].querySelector('svg .pt');
        if (c) c.dispatchEvent(new MouseEvent('mouseenter', { clientX: 120, clientY: 120 }));
      }
    }
    document.body.setAttribute('data-ready', 'true');
  }
  if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', init); else init();
})();
)JS";
}

}  // namespace lotus::studies::report_html
