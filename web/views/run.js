// One run: its statistics, its time series against strain, and the convergence of μ.
import { api } from "../api.js";
import { escapeHtml, isNumber, plain, withError } from "../format.js";
import { statusColour } from "../colors.js";
import { errorKeyOf, parameters, statistics } from "../schema.js";
import { drawFigure, figureCard as card } from "../plot.js";

const SERIES = [
  ["mu", "μ", "Macroscopic friction τ/P from the wall forces; grey: before the steady part (the braked transient and what the truncation left out)."],
  ["phi", "φ", "Packing fraction in the bulk."],
  ["Z", "Z", "Coordination number 2·contacts/grains."],
  ["H", "H", "Gap between the walls; its fluctuations give δE_g."],
  ["I", "measured I", "The bulk's inertial number at each sample; from the wall brake's release on, V is held so that its 0.25-strain window means meet I_target."],
  ["V", "V", "Top wall speed (d·sqrt(P/m)): V = c·I·H in the braked transient, then held on the target I."],
];

// The statistics table: the state point, every statistic of the server's table (with its
// error where it has one), the other parameters, then the run's own record; each with its unit
// and its meaning (as the tooltip) from the schema.
const RECORD_KEYS = ["steps", "steady_test", "attempts", "worker", "wall_seconds", "cpu_seconds", "particle_steps_per_second"];

function statsRows() {
  const errorKeys = new Set(statistics().map((row) => errorKeyOf(row.key)).filter(Boolean));
  const parameter = (p) => ({ key: p.key, error: null, unit: p.unit, meaning: p.help });
  const point = parameters().filter((p) => p.section === "point").map(parameter);
  const measured = statistics().filter((row) => !errorKeys.has(row.key))
    .map((row) => ({ key: row.key, error: errorKeyOf(row.key), unit: row.unit, meaning: row.meaning }));
  const others = parameters().filter((p) => p.section !== "point").map(parameter);
  const record = RECORD_KEYS.map((key) => ({ key, error: null, unit: "", meaning: "" }));
  return [...point, ...measured, ...others, ...record];
}

function statValue(run, { key, error, unit }) {
  const value = error && isNumber(run[error]) ? withError(run[key], run[error]) : isNumber(run[key]) ? plain(run[key], 6) : escapeHtml(run[key]);
  return unit ? `${value} <span class="muted small">${escapeHtml(unit)}</span>` : value;
}

// A run with the truncation off (max_transient_strain 0) measured from transient_strain whatever
// its flow did then: said where its measured I is, not left to a 0 in the table.
function steadyTestNote(run) {
  if (run.steady_test !== false) return "";
  const from = isNumber(run.transient_strain) ? ` ${plain(run.transient_strain)}` : "";
  return `<p class="muted" id="steady-test-note">truncation off: measured from transient_strain${from}
    (max_transient_strain 0), not from where the record is steady; V held on the target I</p>`;
}

function line(name, x, y, colour) {
  return { type: "scatter", mode: "lines", name, x, y, line: { color: colour, width: 1.2 } };
}

export function createRunView(root, runId) {
  root.innerHTML = `
    <p class="crumbs"><a href="#/" id="back-link">← all campaigns</a></p>
    <section class="panel" id="run-header"><p class="muted">Loading run ${escapeHtml(runId)}…</p></section>
    <section class="panel"><h2>Time series</h2><div class="figures two">
      ${SERIES.map(([key, label, caption]) => card(`series-${key}`, `${label} against strain`, caption)).join("")}
    </div></section>
    <section class="panel"><h2>Convergence</h2><div class="figures wide">
      ${card("convergence", "Running mean of μ ± standard error", "Block-averaged error of the running mean (the engine's Flyvbjerg–Petersen blocking with Jonsson's level, computed by the server); the band is the stored result.")}
    </div></section>
    <section class="panel"><h2>Statistics</h2><div id="run-stats"></div></section>`;

  let shown = "";

  function renderHeader(run) {
    const campaignLink = run.campaign_id !== undefined
      ? `<a href="#/campaign/${encodeURIComponent(run.campaign_id)}">← campaign ${escapeHtml(run.campaign_id)}</a>` : `<a href="#/">← all campaigns</a>`;
    root.querySelector(".crumbs").innerHTML = campaignLink;
    root.querySelector("#run-header").innerHTML = `<h2>Run ${escapeHtml(run.run_id)}
        <span class="badge" style="background:${statusColour(run.status)}">${escapeHtml(run.status)}</span></h2>
      <p>S = ${plain(run.S)} · I = ${plain(run.I_target)} (measured ${withError(run.I, run.I_err)}) · μp = ${plain(run.mu_p)}
        · strain ${plain(run.strain)} · μ = ${withError(run.mu, run.mu_err)}</p>
      ${steadyTestNote(run)}
      ${run.message ? `<p class="error-text">${escapeHtml(run.message)}</p>` : ""}`;
    root.querySelector("#run-stats").innerHTML = `<dl class="stats">${statsRows().filter(({ key }) => run[key] !== undefined && run[key] !== null)
      .map((row) => `<div title="${escapeHtml(row.meaning)}"><dt>${row.key}</dt><dd>${statValue(run, row)}</dd></div>`)
      .join("")}</dl>`;
  }

  function renderSeries(run) {
    const series = run.series ?? {};
    const strain = series.strain ?? [];
    // Samples start with the shear, transient included; the statistics (and so the running mean)
    // use only the samples after measuring_start_strain (where the steady part of the record
    // begins, decided from the data; transient_strain for runs that do not report it).
    const transient = isNumber(run.measuring_start_strain) ? run.measuring_start_strain
      : isNumber(run.transient_strain) ? run.transient_strain : null;
    const transientShade = transient !== null && strain.length && strain[0] < transient
      ? [{ type: "rect", xref: "x", yref: "paper", x0: strain[0], x1: transient, y0: 0, y1: 1, fillcolor: "rgba(0,0,0,0.06)", line: { width: 0 } }]
      : [];
    for (const [key, label] of SERIES) {
      const values = series[key] ?? [];
      drawFigure(root.querySelector(`#series-${key}`), {
        traces: values.length ? [line(key, strain.slice(0, values.length), values, "#2a6fdb")] : [],
        shapes: transientShade,
        x: { title: "strain γ" },
        y: { title: label },
        showlegend: false,
        emptyReason: "no samples stored for this run yet",
      });
    }
    // The running mean of μ and its block-averaged error come from the server (mu_running, the
    // engine's statistics::block_average of each prefix); older servers sent series.mu_mean.
    const running = run.mu_running?.mean
      ? run.mu_running
      : series.mu_mean?.length
        ? { strain: strain.slice(-series.mu_mean.length), mean: series.mu_mean, error: series.mu_mean_err ?? [] }
        : { strain: [], mean: [], error: [] };
    const traces = [];
    if (running.mean.length) {
      const upper = running.mean.map((m, i) => m + (running.error[i] ?? 0));
      const lower = running.mean.map((m, i) => m - (running.error[i] ?? 0));
      traces.push({ type: "scatter", mode: "lines", name: "mean + err", x: running.strain, y: upper, line: { width: 0 }, showlegend: false, hoverinfo: "skip" });
      traces.push({ type: "scatter", mode: "lines", name: "± error", x: running.strain, y: lower, fill: "tonexty", fillcolor: "rgba(42,111,219,0.2)", line: { width: 0 }, hoverinfo: "skip" });
      traces.push(line("running mean μ", running.strain, running.mean, "#2a6fdb"));
    }
    const shapes = [];
    if (isNumber(run.mu) && running.mean.length) {
      const err = isNumber(run.mu_err) ? run.mu_err : 0;
      shapes.push({ type: "rect", xref: "paper", x0: 0, x1: 1, y0: run.mu - err, y1: run.mu + err, fillcolor: "rgba(58,166,85,0.15)", line: { width: 0 } });
      shapes.push({ type: "line", xref: "paper", x0: 0, x1: 1, y0: run.mu, y1: run.mu, line: { color: "#3aa655", width: 1, dash: "dash" } });
    }
    drawFigure(root.querySelector("#convergence"), {
      traces, shapes, x: { title: "strain γ" }, y: { title: "⟨μ⟩" }, emptyReason: "fewer than 8 samples",
    });
  }

  async function refresh() {
    let run;
    try {
      run = await api.get(`/api/runs/${encodeURIComponent(runId)}`);
    } catch (error) {
      if (error.status === 404) root.querySelector("#run-header").innerHTML = `<p class="error-text">No run ${escapeHtml(runId)}: ${escapeHtml(error.message)}</p>`;
      throw error;
    }
    const text = JSON.stringify(run);
    if (text === shown) return;
    shown = text;
    renderHeader(run);
    renderSeries(run);
  }

  return { refresh, dispose() {} };
}
