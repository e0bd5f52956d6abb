// The campaign page of large campaigns in headless Chromium: how long until it paints, and what
// an idle poll costs. Plain node script; exit code 0 = every check passed.
//
//   node web/tests/campaign_page.test.mjs BASE_URL TOKEN CAMPAIGN[,CAMPAIGN...]
//
// Per campaign it prints the times from navigation to the header (progress bar), the grid (one
// cell per run) and the figures (Fig. 1a with points), and checks that over IDLE_S seconds
// (default 7) of an unchanged campaign every request is the campaign's conditional poll,
// answered 304 without a body, at most one per 2-second poll. Timings are reported, not
// checked (bench/http_load.sh records them); CHROMIUM as in dashboard.test.mjs.
import { chromium } from "playwright-core";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";

const baseUrl = (process.argv[2] ?? "http://127.0.0.1:8080").replace(/\/$/, "");
const token = process.argv[3] ?? "";
const campaigns = (process.argv[4] ?? "1").split(",").filter(Boolean);
const idleMs = Number(process.env.IDLE_S ?? 7) * 1000;
const POLL_MS = 2000;
// Until Fig. 1a and Fig. 3 are drawn (FIGURES_TIMEOUT_S; Plotly draws 10 000 runs' points in tens
// of seconds on a loaded machine).
const figuresTimeoutMs = Number(process.env.FIGURES_TIMEOUT_S ?? 60) * 1000;

let passed = 0;
let failed = 0;
function check(condition, what, detail = "") {
  if (condition) passed += 1;
  else failed += 1;
  console.log(`${condition ? "ok" : "not ok"} - ${what}${detail ? ` (${detail})` : ""}`);
  return condition;
}
const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

async function followCampaign(context, id) {
  const page = await context.newPage();
  const errors = [];
  page.on("pageerror", (error) => errors.push(error.message));
  // The token the dashboard would ask for, already in this tab's session storage.
  await page.addInitScript((t) => sessionStorage.setItem("granular.token", t), token);
  // Static files first (cached by the browser as on a second visit), so the timing is the
  // campaign's data, not plotly.min.js.
  await page.goto(`${baseUrl}/#/none`);
  await page.waitForLoadState("networkidle");
  // Every API answer, stamped when its response arrives ("requestfinished" does not fire for a
  // 304 without a body in Chromium, so the idle polls would go uncounted).
  const apiRequests = [];
  page.on("response", (response) => {
    if (!response.url().includes("/api/")) return;
    const entry = { at: Date.now(), url: response.url().replace(baseUrl, ""), status: response.status(), bytes: -1 };
    apiRequests.push(entry);
    const declared = Number(response.headers()["content-length"] ?? 0);
    response.body().then((body) => { entry.bytes = Math.max(body.length, declared); }, () => { entry.bytes = declared; });
  });

  // The times are taken in the page: a MutationObserver notes when the header, the full grid and
  // the figures are in the DOM, and the first task after the next frame notes when they were
  // painted. (A waitForFunction poll runs on the page's main thread too, so it would report
  // the end of whatever long task follows the paint, not the paint.)
  await page.evaluate((hash) => {
    const start = performance.now();
    window.__paintStart = start;
    const marks = (window.__paintMarks = {});
    const painted = (name) => requestAnimationFrame(() => setTimeout(() => { marks[name] = performance.now() - start; }, 0));
    // Every run is in the grid: one link each, or (large campaigns) one cell of a canvas each.
    const gridShows = (cells) => {
      const grid = document.querySelector("#grid");
      return Number(grid?.dataset.cells) === cells &&
        (grid.querySelectorAll(".cell").length === cells || grid.querySelectorAll("canvas.grid-canvas").length > 0);
    };
    const seen = new Set();
    const observer = new MutationObserver(() => {
      const progress = document.querySelector("#campaign-header .progress");
      if (progress && !seen.has("header")) { seen.add("header"); painted("header"); }
      const cells = Number(progress?.dataset.total ?? -1);
      if (cells > 0 && !seen.has("grid") && gridShows(cells)) { seen.add("grid"); painted("grid"); }
      const points = (id) => document.querySelector(`${id} .plot`)?.querySelectorAll(".scatterlayer .point").length ?? 0;
      if (!seen.has("figures") && points("#fig-1a") > 0 && points("#fig-3") > 0) { seen.add("figures"); painted("figures"); }
      if (seen.size === 3) observer.disconnect();
    });
    observer.observe(document.body, { subtree: true, childList: true, attributes: true });
    location.hash = hash;
  }, `#/campaign/${encodeURIComponent(id)}`);
  await page.waitForFunction(() => window.__paintMarks?.figures !== undefined, null, { timeout: figuresTimeoutMs, polling: 100 });
  const { header, grid, figures, cells } = await page.evaluate(() => ({
    ...Object.fromEntries(Object.entries(window.__paintMarks).map(([k, v]) => [k, Math.round(v)])),
    cells: Number(document.querySelector("#campaign-header .progress").dataset.total),
  }));
  // (The warm-up page's list poll is not the campaign page's.)
  const campaignUrl = `/api/campaigns/${encodeURIComponent(id)}`;
  const loaded = apiRequests.filter((r) => r.url.startsWith(campaignUrl));
  const loadRequests = loaded.length;
  const loadBytes = loaded.reduce((n, r) => n + Math.max(0, r.bytes), 0);
  const total = cells;
  console.log(`# campaign ${id}: ${total} runs; header ${header} ms, grid ${grid} ms, figures ${figures} ms; ` +
    `${loadRequests} API requests, ${(loadBytes / 1e6).toFixed(2)} MB of bodies`);
  console.log(`# timing ${JSON.stringify({ campaign: id, runs: total, header_ms: header, grid_ms: grid, figures_ms: figures, requests: loadRequests, bytes: loadBytes })}`);
  check(grid > 0 && total > 0, `campaign ${id}: the grid shows one cell per run`, `${total} cells`);
  check(loadRequests <= 6, `campaign ${id}: the page loads with at most 6 API requests`,
    loaded.map((r) => `${r.url} ${r.status}`).join(", "));

  // Idle: nothing changes on the server while the page keeps polling. (The page polls again
  // once it has drawn every figure: at 10 000 runs that is long after Fig. 1a and Fig. 3.)
  await page.waitForFunction(() => document.querySelector("[data-drawn-revision]") !== null, null, { timeout: figuresTimeoutMs, polling: 200 });
  const drawn = await page.evaluate(() => Math.round(performance.now() - window.__paintStart));
  console.log(`# campaign ${id}: every figure drawn at ${drawn} ms`);
  await sleep(POLL_MS + 500);
  const idleStart = Date.now();
  await sleep(idleMs);
  const idle = apiRequests.filter((r) => r.at >= idleStart && r.at < idleStart + idleMs);
  const polls = Math.ceil(idleMs / POLL_MS);
  check(idle.length >= 1 && idle.length <= polls, `campaign ${id}: an idle poll is one request`,
    `${idle.length} requests in ${idleMs} ms (≤ ${polls} polls)`);
  // One request per poll: consecutive idle requests are a poll period apart, never two in one.
  // Two requests of one poll come milliseconds apart; a poll delayed by a loaded machine is
  // followed by a shorter gap to the next one on schedule (2581 then 1451 ms seen in CI beside
  // two simulations), so the bound is half a period.
  const gaps = idle.slice(1).map((r, k) => r.at - idle[k].at);
  check(gaps.every((gap) => gap >= POLL_MS * 0.5), `campaign ${id}: each idle poll makes a single request`,
    `gaps ${gaps.join(", ")} ms`);
  check(idle.every((r) => r.url === campaignUrl && r.status === 304 && r.bytes === 0),
    `campaign ${id}: every idle request is the campaign's 304 without a body`,
    idle.map((r) => `${r.url} ${r.status} ${r.bytes} B`).join(", "));
  check(errors.length === 0, `campaign ${id}: no uncaught errors in the page`, errors.join(" | "));
  await page.close();
}

async function main() {
  const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), "granular-chromium-"));
  const context = await chromium.launchPersistentContext(userDataDir, {
    executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
    headless: true,
    viewport: { width: 1360, height: 900 },
    args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
      "--disable-background-networking", "--disable-component-update", "--disable-sync"],
  });
  try {
    for (const id of campaigns) await followCampaign(context, id);
  } finally {
    await context.close();
    fs.rmSync(userDataDir, { recursive: true, force: true });
  }
}

try {
  await main();
} catch (error) {
  check(false, "test ran to the end", error.stack ?? String(error));
}
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed === 0 && passed > 0 ? 0 : 1);
