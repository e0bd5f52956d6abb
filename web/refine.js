// The campaign's adaptive refinement (issue 25; GET /api/campaigns/{id} "refine", web/API_SHAPES.md):
// the budget, each target with its columns (met or not, with the precision now), and the runs
// the planner added with why. The numbers are the server's; this only lays them out.
import { coreHours as hours, escapeHtml, plain } from "./format.js";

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
  const runs = added.length
    ? `<details><summary>${added.length} run${added.length === 1 ? "" : "s"} added by the planner</summary><ul class="refine-added">${added
        .map((r) => `<li><a href="#/run/${encodeURIComponent(r.run_id)}"><code>${escapeHtml(r.run_id)}</code></a>: ${escapeHtml(r.why)}</li>`)
        .join("")}</ul></details>`
    : `<p class="muted small">No run added yet: the grid's runs come first.</p>`;
  return `<p class="cost small" id="refine-budget">${escapeHtml(spent)}</p>${targets.join("")}${runs}`;
}

// The run ids the planner added, with why (the grid marks them).
export function addedRunReasons(refine) {
  return new Map((refine?.added_runs ?? []).map((r) => [r.run_id, r.why]));
}
