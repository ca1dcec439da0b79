/* The book's kernel-free explorer (markup and data: fishlib/explorer/static.py and grid.py).
 *
 * Served with every page; fills each .fishlib-explorer it finds from the grid of seasons in its
 * <script type="application/json" class="fx-data">, computed when the book was built. Sliders
 * pick grid indices, checkboxes pick controllers; each change redraws four SVG panels (weight
 * against the reference, feeding, fish alive, the water's UIA), the legend, the table and the
 * survivors' note.
 * The panels are drawn in CSS pixels (viewBox = rendered size), so text keeps FONT px at any
 * width; they are redrawn when their width changes. Nothing is fetched.
 *
 * The setting is also kept in the page's address (#fx=level.height.day.fish.controllers, one
 * digit per controller), so a link reproduces it: "Link to this setting" is that address, and
 * "Download CSV" saves the seasons shown (one row per day; the weight on the days the page
 * draws it) as a file made in the browser.
 */
(function () {
  "use strict";
  var FONT = 13;                                   // px, every label of the panels
  var HEIGHT = {w: 300, f: 210, a: 210, u: 210};   // px, panel heights
  var M = {l: 58, r: 12, t: 10, b: 42};            // px, margins around each plot

  function esc(s) {
    return String(s).replace(/&/g, "&amp;").replace(/</g, "&lt;").replace(/>/g, "&gt;");
  }
  function r1(x) { return Math.round(x * 10) / 10; }
  // a round tick step giving about n ticks up to vmax
  function niceStep(vmax, n) {
    var raw = vmax / n, mag = Math.pow(10, Math.floor(Math.log(raw) / Math.LN10)), m = raw / mag;
    return (m <= 1 ? 1 : m <= 2 ? 2 : m <= 2.5 ? 2.5 : m <= 5 ? 5 : 10) * mag;
  }

  function Explorer(root) {
    var D = JSON.parse(root.querySelector("script.fx-data").textContent);
    var q = function (sel) { return root.querySelector(sel); };
    var sl = {level: q("input[name=level]"), height: q("input[name=height]"), day: q("input[name=day]"),
              fish: q("input[name=fish]")};
    var boxes = root.querySelectorAll(".fx-boxes input[type=checkbox]");
    var rows = root.querySelectorAll("tr.fx-row");
    var svg = {w: q("svg.fx-svg-w"), f: q("svg.fx-svg-f"), a: q("svg.fx-svg-a"), u: q("svg.fx-svg-u")};
    var allDays = [];
    for (var d = 1; d <= D.n_days; d++) { allDays.push(d); }

    // the setting of the sliders: grid indices, the flat spike index and what it means
    function setting() {
      var hi = +sl.height.value, di = +sl.day.value;
      return {level: +sl.level.value, fish: +sl.fish.value, height: hi - 1, day: di,
              spike: hi === 0 ? 0 : 1 + (hi - 1) * D.spike_days.length + di,
              spikeDay: hi === 0 ? null : D.spike_days[di]};
    }
    function run(c, s) { return D.runs[c][D.index[c][s.level][s.spike][s.fish]]; }

    // the address fragment: slider indices and one 0/1 per controller; only the first explorer of a page uses it
    var first = root === document.querySelector(".fishlib-explorer");
    function hashOf() {
      var on = "";
      for (var k = 0; k < boxes.length; k++) { on += boxes[k].checked ? "1" : "0"; }
      return "fx=" + [sl.level.value, sl.height.value, sl.day.value, sl.fish.value, on].join(".");
    }
    function fromHash() {
      var m = /(?:^#|&)fx=(\d+)\.(\d+)\.(\d+)\.(\d+)\.([01]+)/.exec(window.location.hash);
      if (!first || !m) { return; }
      var names = ["level", "height", "day", "fish"];
      for (var i = 0; i < 4; i++) {   // out-of-range values are clamped by the range inputs themselves
        sl[names[i]].value = m[i + 1];
      }
      for (var k = 0; k < boxes.length && k < m[5].length; k++) { boxes[k].checked = m[5][k] === "1"; }
    }
    var share = document.createElement("p");
    share.className = "fx-share";
    share.innerHTML = "<a class='fx-link' href='#'>Link to this setting</a> \u00b7 " +
                      "<a class='fx-csv' href='#' download='fishlib-explorer.csv'>Download CSV</a> " +
                      "<span class='fx-hint'>(the seasons shown, one row per day)</span>";
    q(".fx-table").insertAdjacentElement("afterend", share);
    q(".fx-csv").addEventListener("click", function () { this.href = csvUrl(); });

    // the seasons shown as CSV: day, reference, then weight, feeding and fish alive per controller
    function csv() {
      var s = setting(), water = D.water[s.level][s.spike], head = ["day", "reference_g", "UIA_mg_L"], cols = [], k, i, d;
      for (k = 0; k < D.controllers.length; k++) {
        if (!boxes[k].checked) { continue; }
        var c = D.controllers[k], r = run(c, s), alive = [], w = {}, j = 0;
        for (d = 1; d <= D.n_days; d++) {   // the alive list holds (day, count) at each change
          while (j + 1 < r.alive.length && r.alive[j + 1][0] <= d) { j++; }
          alive.push(r.alive[j][1]);
        }
        for (i = 0; i < D.days.length; i++) { w[D.days[i]] = r.w[i]; }
        cols.push({w: w, f: r.f, alive: alive, uia: r.uia || null});
        head.push(c + " weight_g", c + " f", c + " alive");
        if (r.uia) { head.push(c + " UIA_mg_L"); }
      }
      var ref = {}, lines = ["# fishlib explorer: UIA mean " + D.levels[s.level] + " mg/L; " +
        (s.height < 0 ? "no spike" : "spike " + D.spike_heights[s.height] + " mg/L on day " + s.spikeDay) +
        "; " + D.n_fish[s.fish] + " fish", head.join(",")];
      for (i = 0; i < D.days.length; i++) { ref[D.days[i]] = D.reference[i]; }
      for (d = 1; d <= D.n_days; d++) {
        var row = [d, d in ref ? ref[d] : "", water[d - 1]];
        for (k = 0; k < cols.length; k++) {
          row.push(d in cols[k].w ? cols[k].w[d] : "", cols[k].f[d - 1] / 100, cols[k].alive[d - 1]);
          if (cols[k].uia) { row.push(cols[k].uia[d - 1]); }
        }
        lines.push(row.join(","));
      }
      return lines.join("\n") + "\n";
    }
    var url = null;
    function csvUrl() {
      if (url) { URL.revokeObjectURL(url); }
      url = URL.createObjectURL(new Blob([csv()], {type: "text/csv"}));
      return url;
    }

    // one panel: axes with ticks and labels, then the series (polylines) and legend entries
    function panel(name, ymax, ystep, ylabel, series, spikeDay, legend) {
      var el = svg[name], W = Math.max(200, Math.round(el.getBoundingClientRect().width)), H = HEIGHT[name];
      var x0 = M.l, x1 = W - M.r, y0 = M.t, y1 = H - M.b;
      var sx = function (day) { return r1(x0 + (day - 1) / (D.n_days - 1) * (x1 - x0)); };
      var sy = function (v) { return r1(y1 - v / ymax * (y1 - y0)); };
      var s = "", v, x, k, i;
      for (v = 0; v <= ymax + 1e-9; v += ystep) {
        s += "<line x1='" + (x0 - 4) + "' x2='" + x1 + "' y1='" + sy(v) + "' y2='" + sy(v) +
             "' stroke='currentColor' stroke-opacity='0.15'/>";
        s += "<text x='" + (x0 - 7) + "' y='" + (sy(v) + 4) + "' text-anchor='end'>" + (+v.toFixed(2)) + "</text>";
      }
      var every = x1 - x0 < 320 ? 100 : 50;
      for (var t = 0; t <= D.n_days; t += every) {
        x = sx(Math.max(t, 1));
        s += "<line x1='" + x + "' x2='" + x + "' y1='" + y1 + "' y2='" + (y1 + 4) + "' stroke='currentColor'/>";
        s += "<text x='" + x + "' y='" + (y1 + 17) + "' text-anchor='middle'>" + t + "</text>";
      }
      s += "<rect x='" + x0 + "' y='" + y0 + "' width='" + (x1 - x0) + "' height='" + (y1 - y0) +
           "' fill='none' stroke='currentColor'/>";
      s += "<text x='" + ((x0 + x1) / 2) + "' y='" + (H - 6) + "' text-anchor='middle'>" + esc(D.labels.day) + "</text>";
      s += "<text transform='translate(" + (FONT + 2) + "," + ((y0 + y1) / 2) + ") rotate(-90)' " +
           "text-anchor='middle'>" + ylabel + "</text>";
      if (spikeDay !== null) {
        s += "<line class='fx-spike' x1='" + sx(spikeDay) + "' x2='" + sx(spikeDay) + "' y1='" + y0 + "' y2='" + y1 +
             "' stroke='currentColor' stroke-opacity='0.6' stroke-dasharray='2,3'/>";
      }
      for (k = 0; k < series.length; k++) {
        var p = series[k], pts = [];
        for (i = 0; i < p.x.length; i++) {
          if (p.step) {   // hold each value until the next change (the season's end after the last)
            pts.push(sx(p.x[i]) + "," + sy(p.y[i]));
            pts.push(sx(i + 1 < p.x.length ? p.x[i + 1] : D.n_days) + "," + sy(p.y[i]));
          } else {
            pts.push(sx(p.x[i]) + "," + sy(p.y[i]));
          }
        }
        s += "<polyline class='" + p.cls + "' fill='none' stroke='" + p.color + "' stroke-width='" + p.width +
             "'" + (p.dash ? " stroke-dasharray='" + p.dash + "'" : "") + " points='" + pts.join(" ") + "'/>";
      }
      if (legend) {   // top left, one entry per line drawn
        s += "<g class='fx-legend'>";
        for (k = 0; k < legend.length; k++) {
          var ly = y0 + 14 + 17 * k;
          s += "<line x1='" + (x0 + 10) + "' x2='" + (x0 + 36) + "' y1='" + ly + "' y2='" + ly + "' stroke='" +
               legend[k].color + "' stroke-width='2'" + (legend[k].dash ? " stroke-dasharray='" + legend[k].dash + "'" : "") +
               "/><text x='" + (x0 + 42) + "' y='" + (ly + 4) + "'>" + esc(legend[k].label) + "</text>";
        }
        s += "</g>";
      }
      el.setAttribute("viewBox", "0 0 " + W + " " + H);
      el.setAttribute("height", H);
      el.innerHTML = s;
    }

    function redraw() {
      var s = setting(), k, c, r, on = [], wmax = Math.max.apply(null, D.reference);
      var n = D.n_fish[s.fish];
      q(".fx-v-level").textContent = D.levels[s.level].toFixed(3) + " mg/L";
      q(".fx-v-height").textContent = s.height < 0 ? "no spike" :
        D.spike_heights[s.height].toFixed(3) + " mg/L (k1 = " + D.spike_k1[s.height].toFixed(0) + " %/day)";
      q(".fx-v-day").textContent = s.height < 0 ? "(no spike)" : "day " + s.spikeDay;
      q(".fx-v-fish").textContent = n;
      sl.day.disabled = s.height < 0;
      for (k = 0; k < D.controllers.length; k++) {
        on.push(boxes[k].checked);
        if (on[k]) { wmax = Math.max(wmax, Math.max.apply(null, run(D.controllers[k], s).w)); }
      }
      var wstep = niceStep(wmax * 1.05, 5), wtop = wstep * Math.ceil(wmax * 1.05 / wstep);
      var astep = n <= 5 ? 1 : Math.max(1, Math.floor(niceStep(n, 4))), atop = astep * Math.ceil(n / astep);
      var W = [{cls: "fx-ref", x: D.days, y: D.reference, color: "currentColor", width: 1.5, dash: "6,4"}];
      var F = [], A = [], legend = [{label: D.labels.reference, color: "currentColor", dash: "6,4"}];
      var water = D.water[s.level][s.spike], umax = Math.max.apply(null, water);
      var U = [{cls: "fx-u", x: allDays, y: water, color: "currentColor", width: 1.5, dash: "6,4"}];
      var ulegend = [{label: D.labels.water, color: "currentColor", dash: "6,4"}];
      var jumps = {};
      for (k = 0; k < D.controllers.length; k++) {
        c = D.controllers[k];
        r = run(c, s);
        var row = rows[k], cells = row.cells;
        row.hidden = !on[k];
        cells[1].textContent = r.s.deaths + "/" + r.s.n_fish;
        cells[2].textContent = r.s.rmse_pct.toFixed(2);
        cells[3].textContent = r.s.food_g.toFixed(1);
        cells[4].textContent = r.s.final_weight_g.toFixed(1);
        cells[5].textContent = r.s.failed_solves;
        if (!on[k]) { continue; }
        var ax = [], an = [], j;
        for (j = 0; j < r.alive.length; j++) { ax.push(r.alive[j][0]); an.push(r.alive[j][1]); }
        W.push({cls: "fx-w fx-w" + k, x: D.days, y: r.w, color: D.colors[k], width: 2});
        F.push({cls: "fx-f fx-f" + k, x: allDays, y: r.f.map(function (v) { return v / 100; }), color: D.colors[k],
                width: 1, step: true});
        A.push({cls: "fx-a fx-a" + k, x: ax, y: an, color: D.colors[k], width: 2, step: true});
        legend.push({label: c, color: D.colors[k]});
        if (r.uia) {   // a controller that sets the water: its own UIA
          U.push({cls: "fx-u fx-u" + k, x: allDays, y: r.uia, color: D.colors[k], width: 2});
          ulegend.push({label: c, color: D.colors[k]});
          umax = Math.max(umax, Math.max.apply(null, r.uia));
        }
        if (r.jump) {   // grouped by what the spike did; one jump per controller
          var key = "The day-" + r.jump.day + " spike leaves " + r.jump.after + " of " + r.jump.before +
                    " fish, and their mean weight jumps overnight: ";
          if (!(key in jumps)) { jumps[key] = []; }
          jumps[key].push(esc(c) + " " + r.jump.w_before.toFixed(1) + " \u2192 " + r.jump.w_after.toFixed(1) + " g");
        }
      }
      var notes = [];
      for (var kk in jumps) { notes.push(kk + jumps[kk].join(", ") + "."); }
      panel("w", wtop, wstep, D.labels.weight_g, W, s.spikeDay, legend);   // fishlib.plots' labels
      panel("f", 1, 0.25, D.labels.f, F, s.spikeDay, null);
      panel("a", atop, astep, D.labels.alive, A, s.spikeDay, null);
      var ustep = niceStep(umax * 1.05, 4), utop = ustep * Math.ceil(umax * 1.05 / ustep);
      panel("u", utop, ustep, D.labels.UIA, U, s.spikeDay, ulegend);
      var note = q(".fx-note");
      note.hidden = notes.length === 0;
      note.innerHTML = notes.length ? "<b>Few survivors.</b> " + notes.join(" ") + " " + esc(D.note) : "";
      q(".fx-link").setAttribute("href", "#" + hashOf());
    }
    function changed() {   // a reader's change: redraw, and keep the address in step (no history entry)
      redraw();
      if (first && window.history && window.history.replaceState) {
        window.history.replaceState(null, "", "#" + hashOf());
      }
    }

    for (var name in sl) { sl[name].addEventListener("input", changed); }
    for (var b = 0; b < boxes.length; b++) { boxes[b].addEventListener("change", changed); }
    var width = -1;
    function resized() {   // the panels are drawn in pixels: redraw when the width changes
      var w = root.getBoundingClientRect().width;
      if (w !== width) { width = w; redraw(); }
    }
    if (window.ResizeObserver) { new ResizeObserver(resized).observe(root); }
    window.addEventListener("resize", resized);
    window.addEventListener("hashchange", function () { fromHash(); redraw(); });
    fromHash();
    redraw();
    q(".fx-nojs").hidden = true;
    root.setAttribute("data-ready", "1");
  }

  function start() {
    var roots = document.querySelectorAll(".fishlib-explorer:not([data-ready])");
    for (var i = 0; i < roots.length; i++) { Explorer(roots[i]); }
  }
  if (document.readyState === "loading") {
    document.addEventListener("DOMContentLoaded", start);
  } else {
    start();
  }
})();
