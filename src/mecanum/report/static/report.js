/* mecanum report: renders each div.plot from its JSON data with the inlined plotly.js.
 *
 * Written for mecanum (MIT licence). The data of a figure is a <script type="application/json">
 * whose id is the div's data-spec: {"traces": [...], "layout": {...}, "data": {column: [...]}}.
 * A trace names its columns (xcol, ycol); they are looked up here, so a column shared by
 * several lines is embedded once. Figures are drawn one after the other without blocking the
 * page; when all are drawn, <html data-plots-rendered="N"> says how many.
 */
(function () {
  "use strict";

  var CONFIG = { responsive: true, displaylogo: false, scrollZoom: false };

  function traces(spec) {
    var data = spec.data;
    return spec.traces.map(function (t) {
      var out = {};
      Object.keys(t).forEach(function (k) {
        if (k !== "xcol" && k !== "ycol") out[k] = t[k];
      });
      out.x = data[t.xcol];
      out.y = data[t.ycol];
      out.hovertemplate = t.xcol + " = %{x}<br>" + t.ycol + " = %{y}<extra>" + t.name + "</extra>";
      return out;
    });
  }

  function renderAll() {
    var root = document.documentElement;
    var divs = Array.prototype.slice.call(document.querySelectorAll("div.plot[data-spec]"));
    var done = 0;
    root.setAttribute("data-plots-total", String(divs.length));
    if (typeof window.Plotly === "undefined") {
      root.setAttribute("data-plots-rendered", "0");
      return;
    }
    function next() {
      if (done >= divs.length) {
        root.setAttribute("data-plots-rendered", String(done));
        return;
      }
      var div = divs[done];
      var spec = JSON.parse(document.getElementById(div.getAttribute("data-spec")).textContent);
      window.Plotly.newPlot(div, traces(spec), spec.layout, CONFIG).then(function () {
        done += 1;
        window.setTimeout(next, 0);
      });
    }
    next();
  }

  // Printing: show the PNG of every figure (the interactive plots do not print well).
  window.addEventListener("beforeprint", function () {
    document.querySelectorAll("details.static").forEach(function (d) {
      d.open = true;
    });
  });

  if (document.readyState === "loading") {
    document.addEventListener("DOMContentLoaded", renderAll);
  } else {
    renderAll();
  }
})();
