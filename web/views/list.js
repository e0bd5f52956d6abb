// The start page: a form to submit a sweep, and every campaign with its progress.
import { api, ApiError } from "../api.js";
import { escapeHtml } from "../format.js";
import { progressBar } from "../progress.js";
import { exampleSweep } from "../schema.js";

// The server's cost estimate of the submitted campaign (granular plan's model, sweeps/cost.hpp).
function estimateText(estimate) {
  if (!estimate) return "";
  const hours = (h) => (h < 1 ? `${(h * 60).toPrecision(2)} core-minutes` : `${h.toPrecision(3)} core-hours`);
  const longest = estimate.longest ? `; longest run ${hours(estimate.longest.core_hours)} (S ${estimate.longest.S}, I ${estimate.longest.I}, μp ${estimate.longest.mu_p})` : "";
  return ` <span id="sweep-estimate">Estimated cost: ${escapeHtml(hours(estimate.core_hours))} in total${escapeHtml(longest)}.</span>`;
}

export function createListView(root) {
  root.innerHTML = `
    <section class="panel">
      <h2>Campaigns</h2>
      <div id="campaign-list"><p class="muted">Loading…</p></div>
    </section>
    <section class="panel">
      <h2>Submit a sweep</h2>
      <form id="sweep-form">
        <p class="muted">Paste a sweep file (JSON, see docs/design.md §3): grid over S, I and μp, system, convergence, measure.</p>
        <textarea id="sweep-input" rows="12" spellcheck="false" placeholder="Paste a sweep file here, or click “Insert example”."></textarea>
        <div class="form-row">
          <button type="submit" id="sweep-submit">Submit campaign</button>
          <button type="button" id="sweep-example" class="secondary">Insert example</button>
          <div id="sweep-result" class="result" aria-live="polite"></div>
        </div>
        <div id="sweep-error" class="error" role="alert" hidden>
          <span class="error-label">Rejected:</span>
          <code class="error-path"></code>
          <span class="error-message"></span>
        </div>
      </form>
    </section>`;

  const form = root.querySelector("#sweep-form");
  const input = root.querySelector("#sweep-input");
  const result = root.querySelector("#sweep-result");
  const errorBox = root.querySelector("#sweep-error");
  root.querySelector("#sweep-example").addEventListener("click", () => {
    // The server's example: its grid, every section at the sweep file's defaults.
    input.value = JSON.stringify(exampleSweep(), null, 2);
  });
  form.addEventListener("submit", async (event) => {
    event.preventDefault();
    errorBox.hidden = true;
    result.textContent = "Submitting…";
    try {
      const created = await api.post("/api/campaigns", input.value);
      result.innerHTML = `Created <a href="#/campaign/${encodeURIComponent(created.id)}" id="sweep-created">campaign ${escapeHtml(created.id)}</a> with ${escapeHtml(created.runs)} runs.` + estimateText(created.estimate);
      refresh();
    } catch (error) {
      result.textContent = "";
      errorBox.querySelector(".error-path").textContent = error instanceof ApiError ? error.path || "(no path)" : "";
      errorBox.querySelector(".error-message").textContent = error.message;
      errorBox.hidden = false;
    }
  });

  const list = root.querySelector("#campaign-list");
  let shown = "";
  async function refresh() {
    // Conditional: an unchanged list is a 304 without a body.
    const { value: campaigns } = await api.getIfChanged("/api/campaigns");
    const text = JSON.stringify(campaigns);
    if (text === shown) return;
    shown = text;
    if (!campaigns.length) {
      list.innerHTML = `<p class="muted">No campaign yet: submit a sweep below.</p>`;
      return;
    }
    list.innerHTML = `<table class="campaigns">
      <thead><tr><th>Campaign</th><th>Status</th><th>Created</th><th class="wide">Progress</th></tr></thead>
      <tbody>${campaigns
        .map((c) => `<tr class="campaign-row" data-campaign-id="${escapeHtml(c.id)}">
          <td><a href="#/campaign/${encodeURIComponent(c.id)}">${escapeHtml(c.name || "(unnamed)")}</a><div class="muted small">id ${escapeHtml(c.id)}</div></td>
          <td><span class="badge status-${escapeHtml(c.status)}">${escapeHtml(c.status)}</span></td>
          <td class="small">${escapeHtml(c.created ?? "")}</td>
          <td>${progressBar(c.progress)}</td></tr>`)
        .join("")}</tbody></table>`;
  }

  return { refresh, dispose() {} };
}
