// A campaign's progress as a stacked bar (converged, unconverged, overlap_bound, failed, running,
// pending) with counts, in the words of the API and the CLI: finished = ended in a final status of
// its own (converged + unconverged + overlap_bound + failed).
import { statusColour } from "./colors.js";

const ORDER = ["converged", "unconverged", "overlap_bound", "failed", "cancelled", "running", "pending"];

export function finishedCount(progress) {
  if (progress?.finished !== undefined) return progress.finished;
  return (progress?.converged ?? 0) + (progress?.unconverged ?? 0) + (progress?.overlap_bound ?? 0) + (progress?.failed ?? 0);
}

export function progressBar(progress) {
  const p = progress ?? {};
  const total = p.total ?? 0;
  const segments = ORDER.filter((k) => (p[k] ?? 0) > 0)
    .map((k) => `<span class="seg seg-${k}" style="width:${(100 * p[k]) / Math.max(total, 1)}%;background:${statusColour(k)}" title="${k}: ${p[k]}"></span>`)
    .join("");
  // "cancelled" and "overlap_bound" are listed only when the server counts them.
  const counts = ORDER.filter((k) => (k !== "cancelled" && k !== "overlap_bound") || p[k] !== undefined).map((k) => `<span class="count count-${k}"><i style="background:${statusColour(k)}"></i>${k} <b>${p[k] ?? 0}</b></span>`).join("");
  const data = ["total", ...ORDER].map((k) => `data-${k}="${p[k] ?? 0}"`).join(" ");
  const percent = total ? Math.round((100 * finishedCount(p)) / total) : 0;
  return `<div class="progress" ${data}>
    <div class="bar" role="progressbar" aria-valuemin="0" aria-valuemax="${total}" aria-valuenow="${finishedCount(p)}">${segments}</div>
    <div class="counts"><span class="count-total">${finishedCount(p)}/${total} finished (${percent}%)</span>${counts}</div>
  </div>`;
}
