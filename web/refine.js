// The campaign's adaptive refinement (issue 25; GET /api/campaigns/{id} "refine", web/API_SHAPES.md):
// the budget, each target with its columns (met or not, with the precision now), and the runs
// the planner added with why. The numbers are the server's; this only lays them out.
import { coreHours as hours, escapeHtml, plain, withError } from "./format.js";

const share = (p) => (p == null ? "not known yet" : `${(100 * p).toPrecision(2)} %`);
const number = (x) => (x == null ? "—" : plain(x, 3));

// A target's name as the sweep file spells it, and what it asks for.
export function targetLabel(target) {
  if (target.line) return `line ${target.line} to ${share(target.precision)} in I*`;
  return `fit ${target.fit} to ±${number(target.error)}`;
}

// The panel's HTML for a campaign answer's `refine` (empty when the campaign has none).
export function refinePanel(refine) {
  if (!refine) return "";
  const spent = `core-hours ${hours(refine.spent_core_hours)} spent, ${hours(refine.committed_core_hours)} committed of the budget ${hours(refine.budget_core_hours)} (${hours(refine.left_core_hours)} left)`;
  const targets = (refine.targets ?? []).map((target) => {
    const columns = (target.columns ?? [])
      .map((c) => `<tr class="refine-column state-${escapeHtml(c.state)}" data-met="${c.met ? "true" : "false"}">
          <td>${number(c.mu_p)}</td><td>${c.S == null ? "every S" : number(c.S)}</td><td>${escapeHtml(c.state)}</td>
          <td>${target.line && c.I_star != null ? number(c.I_star) : "—"}</td>
          <td>${target.line ? share(c.precision_now) : number(c.error_now ?? c.precision_now)}</td>
          <td class="small">${escapeHtml(c.reason ?? "")}</td></tr>`)
      .join("");
    return `<div class="refine-target" data-met="${target.met ? "true" : "false"}">
        <h3>${escapeHtml(targetLabel(target))}: <span class="badge">${target.met ? "met" : "not met"}</span>
          <span class="muted small">now ${target.line ? share(target.precision_now) : number(target.error_now ?? target.precision_now)}</span></h3>
        <table><thead><tr><th>μp</th><th>S</th><th>state</th><th>I*</th><th>${target.line ? "I_err/I*" : "error"}</th><th>why</th></tr></thead>
          <tbody>${columns}</tbody></table></div>`;
  });
  const added = refine.added_runs ?? [];
  // A decision with max_strain took a run the campaign had on to more strain: not a run added.
  const longer = added.filter((r) => r.max_strain).length, fresh = added.length - longer;
  const decided = `${fresh} run${fresh === 1 ? "" : "s"} added by the planner` +
    (longer ? `, ${longer} taken on to more strain` : "");
  const runs = added.length
    ? `<details><summary>${decided}</summary><ul class="refine-added">${added
        .map((r) => `<li><a href="#/run/${encodeURIComponent(r.run_id)}"><code>${escapeHtml(r.run_id)}</code></a>: ${escapeHtml(r.why)}</li>`)
        .join("")}</ul></details>`
    : `<p class="muted small">No run added yet: the grid's runs come first.</p>`;
  return `<p class="cost small" id="refine-budget">${escapeHtml(spent)}</p>${targets.join("")}${runs}`;
}

// The run ids the planner added, with why (the grid marks them).
export function addedRunReasons(refine) {
  return new Map((refine?.added_runs ?? []).map((r) => [r.run_id, r.why]));
}

const sameNumber = (a, b) => a === b || Math.abs(a - b) <= 1e-9 * Math.max(Math.abs(a), Math.abs(b));
const finitePositive = (x) => typeof x === "number" && Number.isFinite(x) && x > 0;

// Every crossing target's bracketed columns at one μp, for Fig. 5: the bracket now
// [I_low, I_high] at each S and the located I* with its error (the server's numbers; a column
// whose crossing is not bracketed yet has none and is left out).
export function crossingBrackets(refine, muP) {
  const out = [];
  for (const target of refine?.targets ?? []) {
    if (!target.line) continue;
    for (const c of target.columns ?? []) {
      if (!sameNumber(c.mu_p, muP) || !finitePositive(c.S) || !finitePositive(c.I_low) || !finitePositive(c.I_high)) continue;
      out.push({ line: target.line, S: c.S, I_low: c.I_low, I_high: c.I_high,
        I_star: finitePositive(c.I_star) ? c.I_star : null, I_err: finitePositive(c.I_err) ? c.I_err : null,
        met: Boolean(c.met), state: c.state ?? "" });
    }
  }
  return out;
}

// The Plotly traces of the brackets, two per line: a shaded vertical segment from I_low to I_high
// at each S (one trace, segments split by nulls) and the located I* ± I_err as an open marker.
// styleOf(line) gives {label, colour, symbol} (colors.js CROSSOVER_STYLE). Each trace carries
// `refinement`: "bracket" or "located" (the browser test finds them by it).
export function bracketTraces(brackets, styleOf) {
  const byLine = new Map();
  for (const b of brackets) {
    if (!byLine.has(b.line)) byLine.set(b.line, []);
    byLine.get(b.line).push(b);
  }
  const traces = [];
  for (const [line, list] of byLine) {
    const style = styleOf(line);
    const rows = [...list].sort((a, b) => a.S - b.S);
    const text = (b) => `${style.label} at S=${plain(b.S)}: bracket [${plain(b.I_low, 3)}, ${plain(b.I_high, 3)}]` +
      (b.I_star == null ? "" : `, I* ${b.I_err == null ? plain(b.I_star, 3) : withError(b.I_star, b.I_err)}`) + ` (${b.met ? "met" : b.state || "not met"})`;
    traces.push({
      type: "scatter", mode: "lines", refinement: "bracket", legendgroup: `${line}-refine`,
      name: `${style.label}: bracket now (refinement)`,
      x: rows.flatMap((b) => [b.S, b.S, null]),
      y: rows.flatMap((b) => [b.I_low, b.I_high, null]),
      text: rows.flatMap((b) => [text(b), text(b), null]),
      line: { color: style.colour, width: 9 }, opacity: 0.3,
      hovertemplate: "%{text}<extra></extra>",
    });
    const located = rows.filter((b) => b.I_star != null);
    if (!located.length) continue;
    traces.push({
      type: "scatter", mode: "markers", refinement: "located", legendgroup: `${line}-refine`,
      name: `${style.label}: I* located (refinement)`,
      x: located.map((b) => b.S), y: located.map((b) => b.I_star), text: located.map(text),
      error_y: { type: "data", array: located.map((b) => b.I_err ?? 0), visible: true, thickness: 2, width: 6, color: style.colour },
      marker: { color: style.colour, symbol: `${style.symbol}-open`, size: 14, line: { color: style.colour, width: 2 } },
      hovertemplate: "%{text}<extra></extra>",
    });
  }
  return traces;
}

// Which runs the refinement added at one μp, for Fig. 5's caption ("" when none): per target,
// the S and I of each (refine.added_runs, read back from the runs' provenance).
export function addedRunsCaption(refine, muP) {
  const added = (refine?.added_runs ?? []).filter((r) => r.target && sameNumber(r.mu_p, muP));
  if (!added.length) return "";
  const byTarget = new Map();
  for (const r of added) {
    if (!byTarget.has(r.target)) byTarget.set(r.target, []);
    byTarget.get(r.target).push(r);
  }
  const parts = [...byTarget].map(([target, runs]) => `${target}: ${[...runs]
    .sort((a, b) => a.S - b.S || a.I - b.I).map((r) => `S=${plain(r.S)} I=${plain(r.I, 3)}`).join(", ")}`);
  return `Added by refinement (${added.length} run${added.length === 1 ? "" : "s"}; marked in the grid): ${parts.join("; ")}.`;
}

// The grid's mark of a run the refinement added (its /runs "refinement"): null for a grid run,
// else {target, title}, the title saying which target it serves, the bracket it narrows (or the
// run it extends from) and its predicted cost.
export function refinedRunMark(refinement) {
  if (!refinement) return null;
  if (!refinement.target) return { target: "", title: `added by refinement: ${refinement.why ?? ""}` };
  if (refinement.max_strain)
    return {
      target: refinement.target,
      title: `taken on to max_strain ${plain(refinement.max_strain)} by refinement for ${refinement.target} at S=${plain(refinement.S)}; predicted ${hours(refinement.predicted_core_hours)} core-hours; ${refinement.reason ?? ""}`,
    };
  const from = sameNumber(refinement.I_low, refinement.I_high)
    ? `from I ${plain(refinement.I_low, 3)}`
    : `narrows the bracket [${plain(refinement.I_low, 3)}, ${plain(refinement.I_high, 3)}]`;
  return {
    target: refinement.target,
    title: `added by refinement for ${refinement.target} at S=${plain(refinement.S)}: ${from}; predicted ${hours(refinement.predicted_core_hours)} core-hours; ${refinement.reason ?? ""}`,
  };
}
