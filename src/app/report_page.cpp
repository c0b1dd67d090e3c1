#include "report_page.hpp"

#include "panflow/core/markup.hpp"
#include "panflow/core/version.hpp"

namespace panflow::app {

namespace {

const char* const kStyle = R"css(
:root { --ink: #1a1a1a; --muted: #5a5a5a; --rule: #d8d8d8; --accent: #1f4e99; }
* { box-sizing: border-box; }
body { margin: 0; font: 15px/1.45 system-ui, -apple-system, "Segoe UI", "DejaVu Sans", sans-serif;
       color: var(--ink); background: #fafafa; }
header, main, footer { max-width: 1500px; margin: 0 auto; padding: 0 20px; }
header h1 { font-size: 1.5em; margin: 18px 0 4px; }
h2 { font-size: 1.15em; margin: 0 0 8px; }
.meta, .note, figcaption { color: var(--muted); }
.failure { color: #a01010; font-weight: 600; }
main.sweep { display: grid; grid-template-columns: minmax(0, 3fr) minmax(300px, 2fr); gap: 16px; }
main.run { display: block; }
section { background: #fff; border: 1px solid var(--rule); border-radius: 6px; padding: 12px 14px;
          margin: 0 0 16px; min-width: 0; }
section.wide { grid-column: 1 / -1; }
svg.figure { width: 100%; height: auto; display: block; }
section.wide svg.figure { max-width: 1100px; }
#phase { outline: none; border-radius: 4px; }
#phase:focus-visible { box-shadow: 0 0 0 3px #8fb3ea; }
rect.cell { cursor: pointer; }
rect.cell:hover { fill: rgba(0, 0, 0, 0.07); }
rect.cell.selected { fill: rgba(31, 78, 153, 0.12); stroke: #0b2e66; stroke-width: 3px; }
table { border-collapse: collapse; }
table.values th, table.summary th { text-align: left; font-weight: 600; padding: 3px 12px 3px 0;
                                    vertical-align: top; white-space: nowrap; }
table.values td, table.summary td { padding: 3px 12px 3px 0; vertical-align: top; }
table.summary tr.section th { padding-top: 12px; color: var(--accent); }
td.reason { font-size: 0.92em; }
.media { display: flex; flex-wrap: wrap; gap: 14px; align-items: flex-start; margin-top: 10px; }
figure { margin: 0; }
figure img, figure video { max-width: 100%; height: auto; display: block; border: 1px solid var(--rule); }
figure.field img { max-width: 640px; }
#d-poster, #d-clip { max-width: 420px; }
pre { background: #f3f3f3; padding: 10px; overflow: auto; max-height: 480px; font-size: 0.88em; }
ul.files { padding-left: 18px; margin: 6px 0; }
a { color: var(--accent); }
footer { color: var(--muted); font-size: 0.88em; padding-bottom: 24px; }
#script-errors { color: #a01010; white-space: pre-wrap; }
@media (max-width: 900px) { main.sweep { display: block; } }
)css";

// Shared by both pages: script errors go into the page.
const char* const kErrorMarker = R"js(
var scriptErrors = 0;
function noteScriptError(text) {
  scriptErrors += 1;
  document.body.setAttribute('data-errors', String(scriptErrors));
  var box = document.getElementById('script-errors');
  if (box) box.textContent += text + '\n';
}
window.addEventListener('error', function (e) {
  noteScriptError('script error: ' + (e.message || e) + (e.lineno ? ' (line ' + e.lineno + ')' : ''));
});
)js";

const char* const kSweepScript = R"js(
(function () {
  'use strict';
  var points = JSON.parse(document.getElementById('points-data').textContent);
  var phase = document.getElementById('phase');
  var cells = Array.prototype.slice.call(phase.querySelectorAll('rect.cell'));
  var cellOf = {};      // point index -> its rect
  var nodePoint = {};   // "fi,ai" -> point index
  var maxFi = 0, maxAi = 0;
  cells.forEach(function (cell) {
    var k = Number(cell.getAttribute('data-point'));
    cellOf[k] = cell;
    var fi = Number(cell.getAttribute('data-fi')), ai = Number(cell.getAttribute('data-ai'));
    nodePoint[fi + ',' + ai] = k;
    if (fi > maxFi) maxFi = fi;
    if (ai > maxAi) maxAi = ai;
    cell.addEventListener('click', function () {
      select(k, true);
      // The arrow keys go on from the clicked cell.
      phase.focus({ preventScroll: true });
    });
  });
  var selected = -1;

  function el(id) { return document.getElementById(id); }
  function text(id, s) { el(id).textContent = s; }
  function fmt(x) { return x === null || x === undefined ? 'n/a' : Number(x).toPrecision(4); }
  // A value cell: the exact number in data-value, a rounded one shown.
  function value(id, x, se, unit) {
    var cell = el(id);
    cell.setAttribute('data-value', x === null ? 'nan' : String(x));
    cell.setAttribute('data-se', se === null || se === undefined ? 'nan' : String(se));
    cell.textContent = fmt(x) + (se === undefined ? '' : ' \u00b1 ' + fmt(se)) + (unit ? ' ' + unit : '');
  }
  function label(s) { return s ? s : '\u2013'; }
  function link(list, href, name, what) {
    if (!href) return;
    var li = document.createElement('li');
    var a = document.createElement('a');
    a.href = href;
    a.textContent = name;
    li.appendChild(a);
    if (what) li.appendChild(document.createTextNode(' ' + what));
    list.appendChild(li);
  }

  function select(k, updateAddress) {
    if (!(k in cellOf)) return;
    var p = points[k];
    if (selected >= 0 && cellOf[selected]) cellOf[selected].classList.remove('selected');
    selected = k;
    cellOf[k].classList.add('selected');
    document.body.setAttribute('data-selected', String(k));
    text('d-title', 'f = ' + p.f + ' Hz, \u03b1 = ' + p.alpha + '\u00b0');
    el('d-hint').hidden = true;
    el('d-table').hidden = false;
    text('d-status', p.status + (p.failure ? ': ' + p.failure : ''));
    text('d-regime', label(p.regime));
    text('d-tangential', label(p.tangential));
    text('d-radial', label(p.radial));
    value('d-confidence', p.confidence, undefined, p.regime ? 'SE past the threshold' : '');
    value('d-omega_t', p.omega_t, p.omega_t_se, 'rad/s');
    value('d-omega_r', p.omega_r, p.omega_r_se, 'rad/s');
    text('d-periods', String(p.periods));
    text('d-reason', p.reason || '\u2013');
    var poster = el('d-poster');
    el('d-poster-box').hidden = !p.thumbnail;
    if (p.thumbnail) { poster.src = p.thumbnail; poster.alt = 'thumbnail of ' + p.stem; }
    else poster.removeAttribute('src');
    var clip = el('d-clip');
    el('d-clip-box').hidden = !p.clip;
    el('d-no-clip').hidden = !!p.clip;
    if (p.clip) {
      if (clip.getAttribute('src') !== p.clip) clip.src = p.clip;
      if (p.thumbnail) clip.poster = p.thumbnail; else clip.removeAttribute('poster');
    }
    else { clip.removeAttribute('src'); clip.load(); }
    var list = el('d-links');
    list.textContent = '';
    link(list, p.summary, 'summary.toml', 'of this point');
    link(list, p.result, p.stem + '.toml', 'the point\'s result');
    link(list, p.scene, 'scene.resolved.toml', 'the point\'s scene');
    link(list, p.log, 'log.txt', 'the worker\'s output');
    link(list, 'sweep.csv', 'sweep.csv', 'all points');
    link(list, 'timings.csv', 'timings.csv', 'wall times');
    if (updateAddress) {
      var fragment = '#f=' + p.f + '&alpha=' + p.alpha;
      try { history.replaceState(null, '', fragment); } catch (e) { location.hash = fragment; }
    }
  }

  function close(a, b) { return Math.abs(a - b) <= 1e-9 * Math.max(1, Math.abs(a), Math.abs(b)); }
  function fromAddress() {
    var params = {};
    location.hash.replace(/^#/, '').split('&').forEach(function (part) {
      var eq = part.indexOf('=');
      if (eq > 0) params[decodeURIComponent(part.slice(0, eq))] = decodeURIComponent(part.slice(eq + 1));
    });
    if (!('f' in params) || !('alpha' in params)) return;
    var f = Number(params.f), alpha = Number(params.alpha);
    for (var k = 0; k < points.length; ++k)
      if (close(points[k].f, f) && close(points[k].alpha, alpha)) { select(k, false); return; }
    text('d-title', 'No point at f = ' + params.f + ', \u03b1 = ' + params.alpha);
  }

  // Arrow keys: to the next point on the grid in that direction (f grows upwards).
  function move(dfi, dai) {
    if (selected < 0) { if (points.length) select(Number(cells[0].getAttribute('data-point')), true); return; }
    var fi = points[selected].fi, ai = points[selected].ai;
    for (;;) {
      fi += dfi; ai += dai;
      if (fi < 0 || ai < 0 || fi > maxFi || ai > maxAi) return;
      var k = nodePoint[fi + ',' + ai];
      if (k !== undefined) { select(k, true); return; }
    }
  }
  document.addEventListener('keydown', function (e) {
    if (e.altKey || e.ctrlKey || e.metaKey) return;
    // Arrow keys belong to the grid unless another control (the clip's
    // player, a link) has the focus.
    var active = document.activeElement;
    if (active && active !== document.body && !phase.contains(active)) return;
    var step = { ArrowLeft: [0, -1], ArrowRight: [0, 1], ArrowUp: [1, 0], ArrowDown: [-1, 0] }[e.key];
    if (!step) return;
    e.preventDefault();
    move(step[0], step[1]);
  });
  window.addEventListener('hashchange', fromAddress);
  fromAddress();
  document.body.setAttribute('data-cells', String(cells.length));
  document.body.setAttribute('data-ready', '1');
})();
)js";

const char* const kRunScript = R"js(
(function () {
  'use strict';
  var figures = document.querySelectorAll('svg.figure').length;
  document.body.setAttribute('data-figures', String(figures));
  document.body.setAttribute('data-ready', '1');
})();
)js";

std::string sweepScriptText = std::string(kErrorMarker) + kSweepScript;
std::string runScriptText = std::string(kErrorMarker) + kRunScript;

}  // namespace

std::string pageHead(const std::string& title) {
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
         "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
         "<meta name=\"generator\" content=\"panflow " +
         escapeMarkup(version()) + "\">\n<title>" + escapeMarkup(title) + "</title>\n<style>" +
         kStyle + "</style>\n</head>\n";
}

std::string pageFooter(const std::string& provenance) {
  std::string s = "<footer><pre id=\"script-errors\"></pre>\n<p>Page written by panflow " +
                  escapeMarkup(version()) +
                  " (<code>panflow report</code>); it links only to files in this folder.";
  if (!provenance.empty()) s += "<br>Made by: <code>" + escapeMarkup(provenance) + "</code>";
  return s + "</p></footer>\n";
}

const char* sweepScript() {
  return sweepScriptText.c_str();
}

const char* runScript() {
  return runScriptText.c_str();
}

}  // namespace panflow::app
