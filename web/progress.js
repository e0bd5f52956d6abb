// A campaign's progress as a stacked bar (the ended runs, then running, then pending) with
// counts, in the words of the API and the CLI. The counts are the server's progress keys, each
// a run status (web/schema.js: progressKeys): finished = ended in a final status of its own.
import { statusColour } from "./colors.js";
import { escapeHtml } from "./format.js";
import { progressKeys, runStatus, runStatuses } from "./schema.js";

// A count's tooltip: its status's meaning, or the statuses counted in it.
function countTitle(key) {
  const counted = runStatuses().filter((row) => row.counted_as === key);
  return counted.length === 1 ? counted[0].meaning : `${counted.map((row) => row.name).join(" + ")}: ${counted.map((row) => row.meaning).join("; ")}`;
}

export function finishedCount(progress) {
  if (progress?.finished !== undefined) return progress.finished;
  return progressKeys().filter((k) => runStatus(k).finished).reduce((n, k) => n + (progress?.[k] ?? 0), 0);
}

export function progressBar(progress) {
  const p = progress ?? {};
  const total = p.total ?? 0;
  const order = progressKeys();
  const segments = order.filter((k) => (p[k] ?? 0) > 0)
    .map((k) => `<span class="seg seg-${k}" style="width:${(100 * p[k]) / Math.max(total, 1)}%;background:${statusColour(k)}" title="${k}: ${p[k]}"></span>`)
    .join("");
  const counts = order.map((k) => `<span class="count count-${k}" title="${escapeHtml(countTitle(k))}"><i style="background:${statusColour(k)}"></i>${k} <b>${p[k] ?? 0}</b></span>`).join("");
  const data = ["total", ...order].map((k) => `data-${k}="${p[k] ?? 0}"`).join(" ");
  const percent = total ? Math.round((100 * finishedCount(p)) / total) : 0;
  return `<div class="progress" ${data}>
    <div class="bar" role="progressbar" aria-valuemin="0" aria-valuemax="${total}" aria-valuenow="${finishedCount(p)}">${segments}</div>
    <div class="counts"><span class="count-total">${finishedCount(p)}/${total} finished (${percent}%)</span>${counts}</div>
  </div>`;
}
