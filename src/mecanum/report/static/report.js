/* mecanum report: renders each div.plot from its JSON data with the inlined plotly.js.
 *
 * Written for mecanum (MIT licence). The data of a figure is a <script type="application/json">
 * whose id is the div's data-spec: {"traces": [...], "layout": {...}, "data": {column: [...]}}.
 * A trace names its columns (xcol, ycol); they are looked up here, so a column shared by
 * several lines is embedded once.
 *
 * plotly.js comes gzipped (window.mecanumPlotlyGzip, base64): it is unpacked with the
 * browser's DecompressionStream after the page has loaded, so that neither its 4.8 MB nor
 * any figure delays the page. Figures are drawn lazily, one at a time and never before the
 * load event: first those on or near the screen (a figure scrolled near goes first), then
 * the others while the browser is idle. When all are
 * drawn, <html data-plots-rendered="N"> says how many; window.mecanumReport.log lists the
 * figures in the order they were drawn, each with whether it was near the screen then.
 */
(function () {
  "use strict";

  var CONFIG = { responsive: true, displaylogo: false, scrollZoom: false };
  var root = document.documentElement;
  var state = { log: [], plotsAtLoad: null, loaded: false, done: new Set() };
  window.mecanumReport = state;

  function traces(spec) {
    var data = spec.data;
    return spec.traces.map(function (t) {
      var out = {};
      Object.keys(t).forEach(function (k) {
        if (k !== "xcol" && k !== "ycol" && k !== "zero_bound") out[k] = t[k];
      });
      out.x = data[t.xcol];
      out.y = data[t.ycol];
      var y = t.zero_bound === undefined ? "%{y}" : "0 (|" + t.ycol + "| ≤ " + t.zero_bound.toExponential(1) + ", round-off)";
      out.hovertemplate = t.xcol + " = %{x}<br>" + t.ycol + " = " + y + "<extra>" + t.name + "</extra>";
      return out;
    });
  }

  function unpackPlotly() {
    if (typeof window.Plotly !== "undefined") return Promise.resolve(true);
    var packed = window.mecanumPlotlyGzip;
    if (typeof packed !== "string") return Promise.resolve(false);
    if (typeof DecompressionStream === "undefined") {
      return Promise.reject(new Error("this browser cannot unpack the plots (no DecompressionStream)"));
    }
    var bin = atob(packed), bytes = new Uint8Array(bin.length), i;
    for (i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
    var stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("gzip"));
    return new Response(stream).text().then(function (code) {
      var script = document.createElement("script");
      script.textContent = code;
      document.head.appendChild(script);
      window.mecanumPlotlyGzip = null;
      return typeof window.Plotly !== "undefined";
    });
  }

  function notice(text) {
    var p = document.createElement("p");
    p.className = "notice";
    p.id = "plots-notice";
    p.textContent = text;
    var main = document.querySelector("main");
    main.insertBefore(p, main.children[1] || null);
  }

  function start() {
    var divs = Array.prototype.slice.call(document.querySelectorAll("div.plot[data-spec]"));
    root.setAttribute("data-plots-total", String(divs.length));
    if (!divs.length) {
      root.setAttribute("data-plots-rendered", "0");
      return;
    }
    // Near the screen: within a screen's height above or below it (read when a figure is
    // chosen, so a scroll puts the figures it brings near first).
    function near(div) {
      var r = div.getBoundingClientRect(), h = window.innerHeight || 800;
      return r.bottom > -h && r.top < 2 * h;
    }
    var busy = false;
    function next() {
      if (busy) return;
      var pending = divs.filter(function (d) { return !state.done.has(d); });
      if (!pending.length) {
        root.setAttribute("data-plots-rendered", String(state.done.size));
        return;
      }
      var close = pending.filter(near);
      var div = close.length ? close[0] : pending[0];
      busy = true;
      var spec = JSON.parse(document.getElementById(div.getAttribute("data-spec")).textContent);
      state.log.push({ id: div.id, near: close.length > 0 });
      window.Plotly.newPlot(div, traces(spec), spec.layout, CONFIG).then(function () {
        state.done.add(div);
        busy = false;
        // Near figures at once; the others when the browser has nothing else to do.
        var more = divs.some(function (d) { return !state.done.has(d) && near(d); });
        if (more || !window.requestIdleCallback) window.setTimeout(next, 0);
        else window.requestIdleCallback(next, { timeout: 500 });
      });
    }
    unpackPlotly().then(
      function (ok) {
        if (!ok) {
          root.setAttribute("data-plots-rendered", "0");
          return;
        }
        document.addEventListener("scroll", function () { if (!busy) window.setTimeout(next, 0); }, { passive: true });
        next();
      },
      function (err) {
        notice("Static report: " + err.message + "; the PNG of each figure is beside this page.");
        root.setAttribute("data-plots-rendered", "0");
      }
    );
  }

  // Printing: the figures drawn so far print; the PNGs beside the page print them all.
  window.addEventListener("beforeprint", function () {
    document.querySelectorAll("details.static").forEach(function (d) {
      d.open = true;
    });
  });

  function onLoad() {
    state.loaded = true;
    state.plotsAtLoad = document.querySelectorAll("div.plot.js-plotly-plot").length;
    root.setAttribute("data-plots-at-load", String(state.plotsAtLoad));
    // After the load event: nothing drawn here holds the page back.
    window.setTimeout(start, 0);
  }

  if (document.readyState === "complete") onLoad();
  else window.addEventListener("load", onLoad);
})();
