import { escapeHtml } from "./format.js";

// The HTML of an empty figure card that drawFigure fills.
export function figureCard(id, title, caption) {
  return `<figure class="card" id="${id}"><figcaption><h3>${escapeHtml(title)}</h3><p class="muted small">${escapeHtml(caption)}</p></figcaption>
    <div class="plot"></div><p class="note"></p></figure>`;
}

// Draws one figure into its card with Plotly, or says why there is nothing to draw.
// Plotly is the global from /vendor/plotly/plotly.min.js (a classic script, not a module).

const BASE_LAYOUT = {
  margin: { l: 64, r: 16, t: 8, b: 48 },
  font: { family: "system-ui, -apple-system, Segoe UI, Roboto, sans-serif", size: 12, color: "#222" },
  paper_bgcolor: "rgba(0,0,0,0)",
  plot_bgcolor: "#fff",
  hovermode: "closest",
  showlegend: true,
  legend: { font: { size: 10 }, orientation: "h", x: 0, xanchor: "left", y: -0.2, yanchor: "top" },
};

const AXIS = { showline: true, mirror: true, linecolor: "#555", ticks: "outside", gridcolor: "#eee", zeroline: false };

const CONFIG = { responsive: true, displaylogo: false, modeBarButtonsToRemove: ["lasso2d", "select2d"] };

// On a log axis spanning two decades or more, label the decades only (Plotly's 2/5 labels crowd
// the narrow cards).
function axis(spec, values) {
  const { title, log, ...rest } = spec ?? {};
  const positive = values.filter((v) => typeof v === "number" && v > 0);
  const decades = positive.length ? Math.log10(Math.max(...positive) / Math.min(...positive)) : 0;
  const step = Math.max(1, Math.ceil(decades / 6));
  const ticks = log && decades >= 2 ? { dtick: step, minor: { ticks: "outside", ticklen: 3, dtick: step === 1 ? "D1" : 1 } } : {};
  return { ...AXIS, type: log ? "log" : "linear", title: { text: title ?? "", standoff: 6 }, exponentformat: "power", ...ticks, ...rest };
}

function valuesOf(traces, key) {
  return traces.flatMap((t) => (Array.isArray(t[key]) ? t[key] : []));
}

export function hasPoints(traces) {
  return traces.some((t) => !t.isFit && Array.isArray(t.x) && t.x.length > 0);
}

// figure: {traces, x: axis spec, y: axis spec, notes: [string], emptyReason: string}
export function drawFigure(card, figure) {
  const plotEl = card.querySelector(".plot");
  const noteEl = card.querySelector(".note");
  const notes = figure.notes ?? [];
  if (!hasPoints(figure.traces)) {
    if (plotEl.data) window.Plotly.purge(plotEl);
    plotEl.hidden = true;
    card.classList.add("empty");
    noteEl.textContent = ["Insufficient data" + (figure.emptyReason ? `: ${figure.emptyReason}.` : "."), ...notes].join("\n");
    return;
  }
  card.classList.remove("empty");
  plotEl.hidden = false;
  noteEl.textContent = notes.join("\n");
  const layout = {
    ...BASE_LAYOUT,
    xaxis: axis(figure.x, valuesOf(figure.traces, "x")),
    yaxis: axis(figure.y, valuesOf(figure.traces, "y")),
    shapes: figure.shapes ?? [],
    showlegend: figure.showlegend ?? true,
    legend: { ...BASE_LAYOUT.legend, ...(figure.legend ?? {}) },
    uirevision: "keep", // live updates keep the user's zoom
  };
  window.Plotly.react(plotEl, figure.traces, layout, CONFIG);
  if (!plotEl.dataset.clickBound) {
    plotEl.dataset.clickBound = "1";
    // A data point that carries its run id opens that run's page.
    plotEl.on("plotly_click", (event) => {
      const runId = event.points?.[0]?.customdata;
      if (runId !== undefined && runId !== null) location.hash = `#/run/${encodeURIComponent(runId)}`;
    });
  }
}
