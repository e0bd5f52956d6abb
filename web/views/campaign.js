// A campaign: progress, actions, Slurm jobs, the grid's state and the paper's figures, live.
import { api } from "../api.js";
import { coreHours as hours, escapeHtml, isNumber, plain, withError } from "../format.js";
import { progressBar } from "../progress.js";
import { addedRunsCaption, crossingBrackets, refinedRunMark, refinePanel } from "../refine.js";
import { stiffnessColour, statusColour, frictionSymbol } from "../colors.js";
import { campaignStatus, errorKeyOf, parameters, runStatuses, statistics } from "../schema.js";
import { drawFigure, figureCard as card } from "../plot.js";
import * as fig from "../figures.js";

const FIGURES = [
  ["fig-1a", "Fig. 1a · μ − μc against I", "μc(S) from the collapse fit (else the global μc); lines: a·I^α.", fig.figMuI],
  ["fig-1b", "Fig. 1b · μc(S)", "Per-S fits of μ(I); dotted: the global μc.", fig.figMuC],
  ["fig-1c", "Fig. 1c · α(μp)", "Exponent of μ(I) = μc + a·I^α against grain friction.", fig.figAlpha],
  ["fig-2a", "Fig. 2a · φc − φ against I", "φc per S; lines: b·I^β per S.", fig.figPhiI],
  ["fig-2b", "Fig. 2b · φc(S)", "Critical packing fraction from the per-S fits.", fig.figPhiC],
  ["fig-3", "Fig. 3 · p.d.f. of |Γ̇ − γ̇| / γ̇", "Local shear rate (Gaussian coarse graining), one curve per run.", fig.figGammaPdf],
  ["fig-3-inset", "Fig. 3 inset · δE_k against I", "Fluctuating kinetic energy per grain; the paper finds δE_k ∝ I.", fig.figDEk],
  ["fig-4a", "Fig. 4a · δZ against I", "Distance to isostaticity; lines: δZ0 + c·I^γ per S; dotted: δZ = 0.", fig.figDZ],
  ["fig-4b", "Fig. 4b · −δZ0(S)", "The paper finds −δZ0 ∝ S^(−1/2).", fig.figDZ0],
];

// The keys of each run the grid and the figures read (?fields= on /runs): with 14 of them 10 000
// runs were 3.6 MB to send and parse instead of 21; the δZ counts (the statistics named dZ and
// dZ_<counting rule> in the server's table, each with its error) add four.
// The figures place runs by their measured I (no error bar along I); `refinement`: why the
// campaign's refinement added a run (the grid marks it).
function runFields() {
  const counts = statistics().map((row) => row.key).filter((key) => /^dZ(_|$)/.test(key) && !key.endsWith("_err"));
  const withErrors = ["mu", "phi", ...counts, "dEk"].flatMap((key) => [key, errorKeyOf(key)]).filter(Boolean);
  const point = parameters().filter((p) => p.section === "point").map((p) => p.key); // S, I_target, mu_p
  return ["run_id", "status", ...point, "I", ...withErrors, "refinement"].join(",");
}

// Above this many runs the grid is drawn on one canvas per μp instead of one link per run, as
// small squares coloured by status (μ in the tooltip): laying out 10 000 labelled links takes
// seconds, drawing 10 000 squares milliseconds, and 100 columns still fit the window.
const CANVAS_GRID_RUNS = 2000;
// Cells shrink (down to 2 px) so that a block fits its card's width; past that the block
// scrolls inside the card (.grid-scroll). Labels are drawn only as often as they fit.
const CELL = { width: 12, height: 12, min: 2, gap: 1, labelWidth: 64, headerHeight: 16 };

// Unicode stand-ins for Plotly's marker symbols, for the legend above the figures.
const GLYPHS = { circle: "●", square: "■", diamond: "◆", "triangle-up": "▲", "triangle-down": "▼", pentagon: "⬟", star: "★", hexagon: "⬢" };


export function createCampaignView(root, campaignId) {
  const RUN_FIELDS = runFields();
  const base = `/api/campaigns/${encodeURIComponent(campaignId)}`;
  delete root.dataset.drawnRevision; // set once this view has drawn everything
  root.innerHTML = `
    <p class="crumbs"><a href="#/">← all campaigns</a></p>
    <section class="panel" id="campaign-header">
      <div id="campaign-summary"><p class="muted">Loading campaign ${escapeHtml(campaignId)}…</p></div>
      <div class="form-row actions">
        <button type="button" id="cancel-button" class="danger">Cancel campaign</button>
        <button type="button" id="resume-button">Resume campaign</button>
        <button type="button" id="retry-button">Retry failed runs</button>
        <label>max strain <input type="number" id="extend-max-strain" min="0" step="any" placeholder="e.g. 100"></label>
        <button type="button" id="extend-button">Extend unconverged runs</button>
        <button type="button" id="csv-button" class="secondary">Download runs (CSV)</button>
        <span id="action-result" class="result" aria-live="polite"></span>
      </div>
    </section>
    <section class="panel" id="slurm-panel"><h2>Slurm jobs of this server</h2>
      <p class="muted small">Slurm workers serve every campaign of this server, not only this one.</p><div id="slurm-jobs"></div></section>
    <section class="panel" id="refine-panel" hidden><h2>Refinement</h2><div id="refine"></div></section>
    <section class="panel"><h2>Grid</h2><div id="grid-legend" class="legend"></div><div id="grid"></div></section>
    <section class="panel"><h2>Figures</h2><div id="stiffness-legend" class="legend"></div>
      <div class="figures" id="figures">${FIGURES.map(([id, title, caption]) => card(id, title, caption)).join("")}</div>
      <div class="figures two" id="figures-5"></div>
    </section>
    <section class="panel"><h2>Fits</h2><div id="fits-table"></div></section>
    <section class="panel" id="exclusions-panel"><h2>Left out of the fits</h2><div id="excluded-runs"></div>
      <h3>Lines of Fig. 5 not found or not fitted</h3><div id="lines-not-found"></div></section>
    <section class="panel"><details><summary>Sweep definition</summary><pre id="definition"></pre></details></section>`;

  const header = root.querySelector("#campaign-summary");
  const actionResult = root.querySelector("#action-result");

  async function act(path, body, label) {
    actionResult.textContent = `${label}…`;
    try {
      await api.post(`${base}/${path}`, JSON.stringify(body));
      actionResult.textContent = `${label}: accepted.`;
      drawnRevision = drawnResultsRevision = null; // redraw everything
      await refresh();
    } catch (error) {
      actionResult.textContent = `${label} refused: ${error.message}${error.path ? ` (${error.path})` : ""}`;
    }
  }
  root.querySelector("#resume-button").addEventListener("click", () => act("resume", {}, "Resume"));
  root.querySelector("#retry-button").addEventListener("click", () => act("retry", {}, "Retry"));
  root.querySelector("#cancel-button").addEventListener("click", () => {
    if (confirm("Cancel this campaign? Pending runs will not start.")) act("cancel", {}, "Cancel");
  });
  // Fetched with the token header (a plain link could not send it), then saved from a blob.
  root.querySelector("#csv-button").addEventListener("click", async () => {
    try {
      const csv = await api.getText(`${base}/runs?format=csv`);
      const link = document.createElement("a");
      link.href = URL.createObjectURL(new Blob([csv], { type: "text/csv" }));
      link.download = `campaign-${campaignId}-runs.csv`;
      link.click();
      URL.revokeObjectURL(link.href);
    } catch (error) {
      actionResult.textContent = `CSV export failed: ${error.message}`;
    }
  });
  root.querySelector("#extend-button").addEventListener("click", () => {
    const value = Number(root.querySelector("#extend-max-strain").value);
    act("extend", value > 0 ? { max_strain: value } : {}, "Extend");
  });

  // The change counters of what the page drew last (null: not drawn yet). /runs follows the
  // campaign's revision, /fits, /crossovers and /gamma_pdfs its results_revision.
  let drawnRevision = null;
  let drawnResultsRevision = null;
  let latest = { runs: [], fits: null, crossovers: null, gammaPdfs: {}, notes: {} };
  let refine = null; // the campaign answer's "refine" (null: a fixed grid)

  let lastHeader = "";
  let disposed = false; // set on navigation: a drawing in progress stops at its next figure

  function renderHeader(campaign) {
    const text = JSON.stringify(campaign);
    if (text === lastHeader) return;
    // (The JSON of the whole answer: a change in it is what brought the page here.)
    lastHeader = text;
    header.innerHTML = `<h2>${escapeHtml(campaign.name || "(unnamed)")} <span class="badge status-${escapeHtml(campaign.status)}">${escapeHtml(campaign.status)}</span></h2>
      <p class="muted small">id ${escapeHtml(campaign.id)}${campaign.created ? ` · created ${escapeHtml(campaign.created)}` : ""}</p>
      ${progressBar(campaign.progress)}
      ${costLine(campaign)}`;
    // The buttons the campaign's status allows (the server's table: "actions" is true or the
    // reason it would refuse, shown as the button's tooltip).
    const buttons = { cancel: "#cancel-button", resume: "#resume-button", retry: "#retry-button", extend: "#extend-button" };
    for (const [action, selector] of Object.entries(buttons)) {
      const button = root.querySelector(selector);
      const verdict = campaign.actions?.[action];
      button.disabled = verdict !== undefined && verdict !== true;
      button.title = typeof verdict === "string" ? verdict : "";
      // Resume only means something for a campaign stopped by the user (cancelled: a status
      // that does not follow its runs).
      if (action === "resume") button.hidden = campaignStatus(campaign.status)?.follows_runs !== false;
    }
    root.querySelector("#definition").textContent = JSON.stringify(campaign.definition ?? {}, null, 2);
    // A sweep with a "refine" section: the budget, its targets and the runs the planner added.
    root.querySelector("#refine-panel").hidden = !campaign.refine;
    root.querySelector("#refine").innerHTML = refinePanel(campaign.refine);
    refine = campaign.refine ?? null;
    const jobs = campaign.slurm_jobs ?? [];
    root.querySelector("#slurm-panel").hidden = false;
    root.querySelector("#slurm-jobs").innerHTML = jobs.length
      ? `<table class="slurm"><thead><tr><th>job id</th><th>state</th><th>workers</th></tr></thead><tbody>${jobs
          .map((j) => `<tr class="slurm-job" data-job-id="${escapeHtml(j.job_id)}"><td><code>${escapeHtml(j.job_id)}</code></td><td>${escapeHtml(j.state)}</td><td>${escapeHtml(j.workers ?? "")}</td></tr>`)
          .join("")}</tbody></table>`
      : `<p class="muted small">No Slurm jobs on this server (runs use the server's local workers or remote workers).</p>`;
  }

  // Core-hours spent (measured) and left by the plan's cost model and the ETA, the numbers
  // `granular run` and `serve` log.
  function costLine(campaign) {
    if (campaign.core_hours_spent == null) return ""; // not computed yet (a huge campaign: next poll)
    let eta = "";
    if (campaign.estimated_end) {
      const left = (Date.parse(campaign.estimated_end) - Date.now()) / 1000;
      eta = ` · ETA <span class="eta" data-eta-seconds="${Math.round(campaign.eta_seconds)}">${escapeHtml(formatDuration(Math.max(0, left)))}</span> (${escapeHtml(new Date(campaign.estimated_end).toLocaleString())})`;
    } else if (campaignStatus(campaign.status)?.open) {
      eta = " · ETA unknown until a run has made progress";
    }
    // Spent: the runs' measured CPU time where they have it; left: the model on the store's calibration.
    const measured = campaign.core_hours_spent_measured_runs > 0 ? ` (CPU time of ${campaign.core_hours_spent_measured_runs} runs)` : "";
    const calibration = campaign.calibration?.text ? ` title="cost model calibration: ${escapeHtml(campaign.calibration.text)}"` : "";
    return `<p class="cost small" id="campaign-cost"${calibration}>core-hours ${hours(campaign.core_hours_spent)} spent${measured}, ${hours(campaign.core_hours_left)} left${eta}</p>`;
  }

  function renderGrid(runs) {
    const allS = [...new Set(runs.map((r) => r.S))];
    const onCanvas = runs.length > CANVAS_GRID_RUNS;
    const byMuP = new Map();
    for (const r of runs) {
      if (!byMuP.has(r.mu_p)) byMuP.set(r.mu_p, []);
      byMuP.get(r.mu_p).push(r);
    }
    const html = [...byMuP.keys()].sort((a, b) => a - b).map((muP) => {
      const rows = byMuP.get(muP);
      const Ss = [...new Set(rows.map((r) => r.S))].sort((a, b) => a - b);
      const Is = [...new Set(rows.map((r) => r.I_target))].sort((a, b) => a - b);
      // One pass over the runs of this μp (a filter per cell would be quadratic in the runs).
      const atCell = new Map();
      for (const r of rows) {
        const key = `${r.S}|${r.I_target}`;
        if (!atCell.has(key)) atCell.set(key, []);
        atCell.get(key).push(r);
      }
      if (onCanvas) return `<div class="grid-block wide"><h4>μp = ${plain(muP)} <span class="muted small">${Ss.length} S × ${Is.length} I</span></h4><div class="grid-scroll"><canvas class="grid-canvas" data-mu-p="${muP}"></canvas></div></div>`;
      const cell = (S, I) => (atCell.get(`${S}|${I}`) ?? []).map((r) => {
        const label = isNumber(r.mu) && fig.hasStatistics(r) ? plain(r.mu, 3) : r.status?.[0]?.toUpperCase() ?? "?";
        const mark = refinedRunMark(r.refinement); // a run the refinement added: outlined, with why
        return `<a class="cell${mark ? " refined" : ""}" href="#/run/${encodeURIComponent(r.run_id)}" data-run-id="${escapeHtml(r.run_id)}" data-status="${escapeHtml(r.status)}"${mark ? ` data-refine-target="${escapeHtml(mark.target)}"` : ""}
          style="background:${statusColour(r.status)}" title="run ${escapeHtml(r.run_id)}: ${escapeHtml(r.status)}, S=${plain(S)}, I=${plain(I)}, μ=${withError(r.mu, r.mu_err)}${mark ? `\n${escapeHtml(mark.title)}` : ""}">${escapeHtml(label)}</a>`;
      }).join("");
      return `<div class="grid-block"><h4>μp = ${plain(muP)}</h4><table class="grid">
        <thead><tr><th>S \\ I</th>${Is.map((I) => `<th>${plain(I, 3)}</th>`).join("")}</tr></thead>
        <tbody>${Ss.map((S) => `<tr><th><span class="swatch" style="background:${stiffnessColour(S, allS)}"></span>${plain(S)}</th>${Is.map((I) => `<td>${cell(S, I)}</td>`).join("")}</tr>`).join("")}</tbody>
      </table></div>`;
    });
    const grid = root.querySelector("#grid");
    grid.innerHTML = html.join("") || `<p class="muted">No runs.</p>`;
    // The number of runs the grid shows, as links or as canvas cells.
    grid.dataset.cells = String(runs.length);
    if (onCanvas) for (const canvas of grid.querySelectorAll("canvas.grid-canvas")) drawGridCanvas(canvas, byMuP.get(Number(canvas.dataset.muP)), allS);
    // One entry per progress count, in the table's order (the statuses counted as one share its colour).
    root.querySelector("#grid-legend").innerHTML = [...new Set(runStatuses().map((row) => row.counted_as))]
      .map((k) => `<span><i style="background:${statusColour(k)}"></i>${k}</span>`).join("") +
      (runs.some((r) => r.refinement) ? `<span><i class="refined-key"></i>added by refinement (hover: target, bracket, predicted cost)</span>` : "") +
      `<span class="muted">cells show μ of finished runs; click a cell for its time series</span>`;
  }

  function renderStiffnessLegend(data) {
    root.querySelector("#stiffness-legend").innerHTML = `<span class="muted">colour = S</span>` +
      data.allS.map((S) => `<span><i style="background:${stiffnessColour(S, data.allS)}"></i>${plain(S)}</span>`).join("") +
      `<span class="muted sep">symbol = μp</span>` +
      data.allMuP.map((m) => `<span><b class="glyph">${GLYPHS[frictionSymbol(m, data.allMuP)] ?? "?"}</b>${plain(m)}</span>`).join("") +
      `<span class="muted sep">open symbol = unconverged run · faded = left out of the fits (listed below) · click a point to open its run</span>`;
  }

  // One figure per task with a paint in between: Plotly takes tens to hundreds of milliseconds
  // per figure for hundreds of runs, and the page (grid, buttons) stays responsive meanwhile.
  async function renderFigures(data, notes) {
    for (const [id, , , build] of FIGURES) {
      await nextPaint();
      if (disposed) return;
      drawFigure(root.querySelector(`#${id}`), build(data));
    }
    const container = root.querySelector("#figures-5");
    for (const muP of data.allMuP) {
      const id = `fig-5-${String(muP).replace(/[^0-9a-z]/gi, "_")}`;
      if (!container.querySelector(`#${id}`)) {
        container.insertAdjacentHTML("beforeend", card(id, `Fig. 5 · crossovers in the (S, I) plane, μp = ${plain(muP)}`,
          "Each line with its power-law fit I ∝ S^exponent (the paper, frictionless: isostatic S^−1.7, δE_k = δE_p at S^−1)."));
      }
      await nextPaint();
      if (disposed) return;
      const figure = fig.figCrossovers(data, muP, crossingBrackets(refine, muP));
      if (notes.crossovers) figure.notes = [notes.crossovers, ...(figure.notes ?? [])];
      const figureCard = container.querySelector(`#${id}`);
      drawFigure(figureCard, figure);
      refinementCaption(figureCard, addedRunsCaption(refine, muP));
    }
    if (notes.fits) root.querySelector("#fits-table").insertAdjacentHTML("afterbegin", `<p class="note">${escapeHtml(notes.fits)}</p>`);
  }

  // A refined campaign's Fig. 5 caption: the shading and the added runs.
  function refinementCaption(figureCard, added) {
    let line = figureCard.querySelector(".refine-caption");
    if (!refine) {
      line?.remove();
      return;
    }
    if (!line) {
      figureCard.querySelector("figcaption").insertAdjacentHTML("beforeend", `<p class="muted small refine-caption"></p>`);
      line = figureCard.querySelector(".refine-caption");
    }
    line.textContent = `Shaded: each refinement target's bracket [I_low, I_high] now at each S; open marker: its located I* ± error. ${added || "No run added by refinement yet."}`;
  }

  function renderFits(data) {
    const globalRows = [];
    const perSRows = [];
    for (const muP of data.allMuP) {
      const muI = data.fitsByMuP.get(muP)?.mu_I;
      globalRows.push(usableRow(`μp = ${plain(muP)} · all S`, muI?.global));
      if (muI?.collapse) globalRows.push(usableRow(`μp = ${plain(muP)} · collapse (μc per S)`, muI.collapse));
      for (const f of muI?.per_S ?? []) perSRows.push(usableRow(`μp = ${plain(muP)} · S = ${plain(f.S)}`, f));
    }
    const table = (rows, caption) => `<table class="fits"><caption>${caption}</caption>
      <thead><tr><th></th><th>μc</th><th>a</th><th>α</th><th>n</th><th>χ²/dof</th></tr></thead>
      <tbody>${rows.join("") || `<tr><td colspan="6" class="muted">No fits yet.</td></tr>`}</tbody></table>`;
    root.querySelector("#fits-table").innerHTML = table(globalRows, "μ(I) = μc + a·I^α for each μp: one μc for all S, and the collapse (one μc per S, shared a and α) when the server gives it; weighted by the runs' errors") +
      `<details><summary>per-S fits (${perSRows.length})</summary>${table(perSRows, "μ(I) = μc + a·I^α for each S")}</details>`;
  }

  // The finished runs the fits and crossovers did not use, and the crossover lines not found, each
  // with the server's reason (the rule and its numbers, docs: README "What reaches a fit").
  function renderExclusions(data) {
    const excluded = data.excludedRuns;
    root.querySelector("#excluded-runs").innerHTML = excluded.length
      ? `<table class="fits excluded"><caption>${excluded.length} finished run${excluded.length === 1 ? "" : "s"} left out of every fit and crossover</caption>
        <thead><tr><th>μp</th><th>S</th><th>I target</th><th>I measured</th><th>status</th><th>rule</th><th>reason</th></tr></thead>
        <tbody>${excluded.map((e) => `<tr class="excluded-run" data-run-id="${escapeHtml(e.run_id)}" data-rule="${escapeHtml(e.rule)}">
          <td>${plain(e.mu_p)}</td><td>${plain(e.S)}</td><td><a href="#/run/${encodeURIComponent(e.run_id)}">${plain(e.I_target, 3)}</a></td>
          <td>${isNumber(e.I) ? plain(e.I, 3) : "–"}</td><td>${escapeHtml(e.status)}</td><td><code>${escapeHtml(e.rule)}</code></td>
          <td class="reason">${escapeHtml(e.reason)}</td></tr>`).join("")}</tbody></table>`
      : `<p class="muted small">${data.fitsByMuP.size ? "Every finished run entered the fits." : "No fits yet."}</p>`;
    const lines = fig.linesNotFound(data);
    root.querySelector("#lines-not-found").innerHTML = lines.length
      ? `<table class="fits lines-not-found"><thead><tr><th>μp</th><th>line</th><th>shape</th><th>runs</th><th>reason</th></tr></thead>
        <tbody>${lines.map((l) => `<tr class="line-not-found"><td>${plain(l.muP)}</td><td>${escapeHtml(l.label)}</td><td>${escapeHtml(l.shape ?? "")}</td>
          <td>${l.runs ?? "–"}</td><td class="reason">${escapeHtml(l.reason)}${l.missing.length
            ? `<details><summary>no crossing along I at ${l.missing.length} S value${l.missing.length === 1 ? "" : "s"}</summary>${l.missing
              .map((m) => `S = ${plain(m.S)}: ${escapeHtml(m.reason)}`).join("<br>")}</details>` : ""}</td></tr>`).join("")}</tbody></table>`
      : `<p class="muted small">${data.crossoversByMuP.size ? "Every line was found and fitted." : "No crossovers yet."}</p>`;
  }

  function usableRow(label, f) {
    if (!f) return `<tr><th>${escapeHtml(label)}</th><td colspan="5" class="muted">not available</td></tr>`;
    if (f.insufficient_data) return `<tr><th>${escapeHtml(label)}</th><td colspan="5" class="muted">insufficient data${f.reason ? `: ${escapeHtml(f.reason)}` : ""}</td></tr>`;
    const muC = isNumber(f.mu_c) ? withError(f.mu_c, f.mu_c_err) : f.mu_c_by_S || f.per_S ? "per S (Fig. 1a)" : "–";
    return `<tr><th>${escapeHtml(label)}</th><td>${muC}</td><td>${withError(f.a, f.a_err)}</td>
      <td>${withError(f.alpha, f.alpha_err)}</td><td>${f.n ?? "–"}</td><td>${plain(f.chi2_dof, 3)}</td></tr>`;
  }

  // One poll. Idle, it is a single conditional GET of the campaign answered 304 without a body;
  // when the campaign changed, only the answers whose counter moved are asked for (also
  // conditionally), and the Γ̇ histograms come in one bulk answer.
  async function refresh() {
    // The first load needs the runs whatever the campaign answer says: asked for together with
    // it, not one round trip later. (Handled here too, so that a 404 is not also an unhandled
    // rejection; awaited below.)
    const firstRuns = drawnRevision === null ? api.getIfChanged(`${base}/runs?fields=${RUN_FIELDS}`) : null;
    firstRuns?.catch(() => {});
    let answer;
    try {
      answer = await api.getIfChanged(base);
    } catch (error) {
      if (error.status === 404) header.innerHTML = `<p class="error-text">No campaign ${escapeHtml(campaignId)}: ${escapeHtml(error.message)}</p>`;
      throw error;
    }
    const campaign = answer.value;
    if (!answer.changed && drawnRevision === campaign.revision && drawnResultsRevision === campaign.results_revision) return;
    renderHeader(campaign); // first paint: the header does not wait for the runs
    const wantRuns = drawnRevision !== campaign.revision;
    const wantResults = drawnResultsRevision !== campaign.results_revision;
    if (!wantRuns && !wantResults) return;
    const ask = (want, path) => (want ? api.getIfChanged(`${base}/${path}`) : Promise.resolve(null));
    // The grid is drawn (and painted) from /runs alone. The analysis answers are asked for
    // after that paint: parsing them (16 MB of histograms at 10 000 runs) on this thread would
    // otherwise hold the grid back, and they are usually the slower ones anyway.
    const runs = await (wantRuns && firstRuns ? firstRuns : ask(wantRuns, `runs?fields=${RUN_FIELDS}`));
    if (runs) latest.runs = runs.value;
    if (wantRuns) {
      renderGrid(latest.runs);
      await nextPaint();
    }
    const [fits, crossovers, gammaPdfs] = await Promise.allSettled([ask(wantResults, "fits"), ask(wantResults, "crossovers"), ask(wantResults, "gamma_pdfs")]);
    let resultsComplete = true;
    if (wantResults) {
      const take = (settled, what) => {
        if (settled.status === "fulfilled") return { value: settled.value.value, note: "" };
        resultsComplete = false;
        return { value: null, note: `${what} unavailable: ${settled.reason.message}` };
      };
      const f = take(fits, "Fits");
      const c = take(crossovers, "Crossovers");
      const g = take(gammaPdfs, "Γ̇ histograms");
      latest = { ...latest, fits: f.value, crossovers: c.value, gammaPdfs: g.value?.gamma_pdfs ?? {},
        notes: { fits: f.note || g.note, crossovers: c.note } };
    }
    const histograms = latest.gammaPdfs;
    const withHistograms = latest.runs.map((r) => (histograms[r.run_id] ? { ...r, gamma_pdf: histograms[r.run_id] } : r));
    const data = fig.campaignData(withHistograms, latest.fits, latest.crossovers);
    renderStiffnessLegend(data);
    renderFits(data);
    renderExclusions(data);
    await renderFigures(data, latest.notes);
    if (disposed) return;
    drawnRevision = campaign.revision;
    if (resultsComplete) drawnResultsRevision = campaign.results_revision;
    root.dataset.drawnRevision = String(campaign.revision); // (the tests wait for the whole page)
  }

  return {
    refresh,
    dispose() {
      disposed = true;
    },
  };
}

function formatDuration(seconds) {
  const s = Math.round(seconds);
  if (s >= 86400) return `${Math.floor(s / 86400)}d ${Math.floor((s % 86400) / 3600)}h`;
  if (s >= 3600) return `${Math.floor(s / 3600)}h ${String(Math.floor((s % 3600) / 60)).padStart(2, "0")}m`;
  if (s >= 60) return `${Math.floor(s / 60)}m ${String(s % 60).padStart(2, "0")}s`;
  return `${s}s`;
}

// One μp block of a large campaign's grid on a canvas: a row per S, a column per target I, each
// cell coloured by status with μ of a finished run; a cell's tooltip and link come from the
// pointer's position (several runs at one (S, I) share the cell side by side).
function drawGridCanvas(canvas, rows, allS) {
  const Ss = [...new Set(rows.map((r) => r.S))].sort((a, b) => a - b);
  const Is = [...new Set(rows.map((r) => r.I_target))].sort((a, b) => a - b);
  const column = new Map(Is.map((I, k) => [I, k]));
  const line = new Map(Ss.map((S, k) => [S, k]));
  const atCell = new Map();
  for (const r of rows) {
    const key = line.get(r.S) * Is.length + column.get(r.I_target);
    if (!atCell.has(key)) atCell.set(key, []);
    atCell.get(key).push(r);
  }
  const { gap, labelWidth, headerHeight } = CELL;
  // As wide as the card allows (square cells, 2..12 px), the block then scrolls in the card.
  const available = Math.max(200, (canvas.closest("#grid")?.clientWidth ?? 800) - 8);
  const fit = Math.floor((available - labelWidth) / Math.max(Is.length, 1)) - gap;
  const w = Math.max(CELL.min, Math.min(CELL.width, fit));
  const h = Math.max(CELL.min, Math.min(CELL.height, w));
  const ratio = window.devicePixelRatio || 1;
  const cssWidth = labelWidth + Is.length * (w + gap);
  const cssHeight = headerHeight + Ss.length * (h + gap);
  canvas.width = Math.ceil(cssWidth * ratio);
  canvas.height = Math.ceil(cssHeight * ratio);
  canvas.style.width = `${cssWidth}px`;
  canvas.style.height = `${cssHeight}px`;
  const g = canvas.getContext("2d");
  g.scale(ratio, ratio);
  g.font = "600 11px system-ui, sans-serif";
  g.textAlign = "center";
  g.textBaseline = "middle";
  g.fillStyle = "#333";
  // A column label every few columns, as far apart as the widest label needs (measured), and a
  // row label every few rows (13 px each): labels never overlap, whatever the cell size.
  const widest = Math.max(0, ...Is.map((I) => g.measureText(plain(I, 3)).width));
  const every = Math.max(1, Math.ceil((widest + 8) / (w + gap)));
  const everyRow = Math.max(1, Math.ceil(13 / (h + gap)));
  g.textAlign = "left";
  Is.forEach((I, k) => {
    const x = labelWidth + k * (w + gap);
    if (k % every === 0 && x + widest <= cssWidth) g.fillText(plain(I, 3), x, headerHeight / 2);
  });
  g.textAlign = "center";
  Ss.forEach((S, k) => {
    const y = headerHeight + k * (h + gap);
    g.fillStyle = stiffnessColour(S, allS);
    g.fillRect(4, y, 8, h);
    if (k % everyRow !== 0) return;
    g.fillStyle = "#333";
    g.textAlign = "right";
    g.fillText(plain(S), labelWidth - 6, y + h / 2);
    g.textAlign = "center";
  });
  const runAt = (x, y) => {
    const k = Math.floor((x - labelWidth) / (w + gap));
    const j = Math.floor((y - headerHeight) / (h + gap));
    if (x < labelWidth || y < headerHeight || k >= Is.length || j >= Ss.length) return null;
    const here = atCell.get(j * Is.length + k) ?? [];
    const slot = Math.floor(((x - labelWidth - k * (w + gap)) / w) * here.length);
    return here[Math.min(Math.max(slot, 0), here.length - 1)] ?? null;
  };
  for (const [key, here] of atCell) {
    const x0 = labelWidth + (key % Is.length) * (w + gap);
    const y0 = headerHeight + Math.floor(key / Is.length) * (h + gap);
    const slice = w / here.length;
    here.forEach((r, n) => {
      g.fillStyle = statusColour(r.status);
      g.fillRect(x0 + n * slice, y0, slice, h);
      if (r.refinement) { // added by refinement: a dark corner
        g.fillStyle = "#111";
        g.fillRect(x0 + n * slice, y0, Math.max(1, slice / 3), Math.max(1, h / 3));
      }
    });
  }
  const pointed = (event) => runAt(event.offsetX, event.offsetY);
  canvas.addEventListener("mousemove", (event) => {
    const r = pointed(event);
    const mark = r && refinedRunMark(r.refinement);
    canvas.title = r ? `run ${r.run_id}: ${r.status}, S=${plain(r.S)}, I=${plain(r.I_target)}, μ=${withError(r.mu, r.mu_err)}${mark ? `\n${mark.title}` : ""}` : "";
    canvas.style.cursor = r ? "pointer" : "default";
  });
  canvas.addEventListener("click", (event) => {
    const r = pointed(event);
    if (r) location.hash = `#/run/${encodeURIComponent(r.run_id)}`;
  });
}

// Resolves once the browser has had the chance to paint what is in the DOM now (the frame after
// this one); the timeout keeps a background tab, where frames do not come, from stalling.
function nextPaint() {
  return new Promise((resolve) => {
    const done = () => setTimeout(resolve, 0);
    const fallback = setTimeout(done, 100);
    requestAnimationFrame(() => {
      clearTimeout(fallback);
      done();
    });
  });
}
