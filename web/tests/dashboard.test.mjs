// Browser test of the dashboard against a running `granular serve` with a real campaign.
// Plain node script (no test framework); exit code 0 = every check passed.
//
//   node web/tests/dashboard.test.mjs [BASE_URL] [TOKEN]
//
// Environment (all optional):
//   BASE_URL            server to test (default http://127.0.0.1:8080; argv[2] wins)
//   TOKEN               bearer token, typed into the dashboard's token form when it asks (argv[3] wins)
//   CAMPAIGN            id of the campaign to follow; otherwise SWEEP, otherwise the first running
//                       campaign in the list (or the first one)
//   SWEEP               path of a (good) sweep file to submit through the form, then follow
//   SCREENSHOT          where to save a full-page PNG of the campaign page (default /tmp/dashboard.png)
//   TIMEOUT_S           how long to wait for finished runs / plot data / progress (default 600)
//   REQUIRE_FITS=1      also require the fitted figures (1b, 1c, 2a, 2b, 4b) to have data
//   EXPECT_SLURM_JOBS=1 require the campaign page to list at least one Slurm job id
//   STEADY_TEST_OFF=1   the campaign's runs have max_transient_strain 0: their run page must say
//                       "truncation off" (and, without it, must not)
//   CHROMIUM            browser binary (default /usr/bin/chromium)
import { chromium } from "playwright-core";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";

const baseUrl = (process.argv[2] ?? process.env.BASE_URL ?? "http://127.0.0.1:8080").replace(/\/$/, "");
const token = process.argv[3] ?? process.env.TOKEN ?? "";
const screenshotPath = process.env.SCREENSHOT ?? "/tmp/dashboard.png";
const timeoutMs = Number(process.env.TIMEOUT_S ?? 600) * 1000;
const requireFits = process.env.REQUIRE_FITS === "1";
// A sweep the server must refuse: the second stiffness is negative.
const BAD_SWEEP = `{"name": "bad", "grid": {"S": [100, -5], "I": [0.01], "mu_p": [0.0]}}`;
const BAD_PATH = "/grid/S/1";
// Figures drawn from the runs alone: they must show points as soon as a run has finished.
const RAW_FIGURES = ["fig-1a", "fig-3-inset", "fig-4a"];
const FITTED_FIGURES = ["fig-1b", "fig-1c", "fig-2a", "fig-2b", "fig-4b"];

let passed = 0;
let failed = 0;
function check(condition, what, detail = "") {
  if (condition) {
    passed += 1;
    console.log(`ok - ${what}${detail ? ` (${detail})` : ""}`);
  } else {
    failed += 1;
    console.log(`not ok - ${what}${detail ? ` (${detail})` : ""}`);
  }
  return condition;
}

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

async function waitFor(predicate, limitMs, intervalMs = 1000) {
  const end = Date.now() + limitMs;
  for (;;) {
    const value = await predicate();
    if (value || Date.now() > end) return value;
    await sleep(intervalMs);
  }
}

// The token form appears on the first 401; fill it when it does.
async function answerTokenForm(page) {
  const dialog = page.locator("#token-dialog");
  if (!(await dialog.isVisible())) return;
  if (!token) throw new Error("the server asks for a token: pass TOKEN");
  await page.fill("#token-input", token);
  await page.click("#token-submit");
  await dialog.waitFor({ state: "hidden", timeout: 10000 });
}

async function progressOf(page) {
  return page.evaluate(() => {
    const el = document.querySelector("#campaign-header .progress");
    if (!el) return null;
    const n = (k) => Number(el.dataset[k] ?? 0);
    return { total: n("total"), converged: n("converged"), unconverged: n("unconverged"), failed: n("failed"), running: n("running"), pending: n("pending") };
  });
}

const finished = (p) => (p ? p.converged + p.unconverged + p.failed : 0);

// Per figure card: drawn marker points in Plotly's data and in its SVG, and the note it shows.
async function figureState(page) {
  return page.evaluate(() =>
    Object.fromEntries([...document.querySelectorAll(".card")].map((card) => {
      const plot = card.querySelector(".plot");
      const traces = (plot?.data ?? []).filter((t) => String(t.mode ?? "").includes("markers"));
      return [card.id, {
        dataPoints: traces.reduce((n, t) => n + (Array.isArray(t.x) ? t.x.length : 0), 0),
        svgPoints: plot?.querySelectorAll(".scatterlayer .point").length ?? 0,
        // The fitted curves, drawn from the server's points (/fits `curve`, `excess_curve`).
        fitPoints: (plot?.data ?? []).filter((t) => t.isFit).reduce((n, t) => n + (Array.isArray(t.x) ? t.x.length : 0), 0),
        fitsWellFormed: (plot?.data ?? []).filter((t) => t.isFit).every((t) => Array.isArray(t.x) && t.x.length > 0 && t.x.length === t.y?.length),
        note: card.querySelector(".note")?.textContent ?? "",
      }];
    })));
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
  const page = context.pages()[0] ?? (await context.newPage());
  const pageErrors = [];
  // Requests still open, to say what a load that does not finish is waiting for.
  const openRequests = new Set();
  page.on("request", (r) => openRequests.add(r.url()));
  page.on("requestfinished", (r) => openRequests.delete(r.url()));
  page.on("requestfailed", (r) => openRequests.delete(r.url()));
  page.on("pageerror", (error) => pageErrors.push(error.message));
  page.on("dialog", (dialog) => dialog.dismiss());
  try {
    // 1. The campaign list shows a campaign with a progress bar.
    try {
      await page.goto(`${baseUrl}/#/`, { timeout: 60000 });
    } catch (error) {
      throw new Error(`${error.message.split("\n")[0]}; still loading: ${[...openRequests].join(", ") || "nothing"}`);
    }
    await waitFor(async () => (await page.locator("#token-dialog").isVisible()) || (await page.locator(".campaign-row").count()) > 0, 30000, 300);
    await answerTokenForm(page);
    await page.waitForSelector(".campaign-row .progress .bar", { timeout: 30000 }).catch(() => {});
    const rows = await page.locator(".campaign-row").count();
    const bars = await page.locator(".campaign-row .progress .bar").count();
    check(rows > 0 && bars === rows, "campaign list shows campaigns with progress bars", `${rows} rows, ${bars} bars`);

    // 2. A bad sweep pasted into the form shows the server's error with its JSON path.
    await page.fill("#sweep-input", BAD_SWEEP);
    await page.click("#sweep-submit");
    await page.waitForSelector("#sweep-error:not([hidden])", { timeout: 15000 }).catch(() => {});
    const shownPath = (await page.textContent("#sweep-error .error-path").catch(() => "")) ?? "";
    const shownMessage = (await page.textContent("#sweep-error .error-message").catch(() => "")) ?? "";
    check(await page.locator("#sweep-error").isVisible(), "bad sweep: error box shown next to the form");
    check(shownPath.includes(BAD_PATH) && shownMessage.trim().length > 0, "bad sweep: error names the JSON path",
      `path "${shownPath}", message "${shownMessage}"`);

    // 3. Choose the campaign to follow.
    let campaignId = process.env.CAMPAIGN ?? "";
    if (!campaignId && process.env.SWEEP) {
      await page.fill("#sweep-input", fs.readFileSync(process.env.SWEEP, "utf8"));
      await page.click("#sweep-submit");
      const link = await page.waitForSelector("#sweep-created", { timeout: 15000 }).catch(() => null);
      check(link !== null, "good sweep submitted through the form creates a campaign");
      campaignId = link ? decodeURIComponent((await link.getAttribute("href")).replace("#/campaign/", "")) : "";
    }
    if (!campaignId) {
      campaignId = await page.evaluate(() => {
        const rows = [...document.querySelectorAll(".campaign-row")];
        const running = rows.find((r) => ["running", "active"].includes(r.querySelector(".badge")?.textContent));
        return (running ?? rows[0])?.dataset.campaignId ?? "";
      });
    }
    if (!check(campaignId !== "", "a campaign to follow", `id ${campaignId}`)) return;

    // 4. The campaign page: progress, then plots with data points once runs have finished.
    await page.goto(`${baseUrl}/#/campaign/${encodeURIComponent(campaignId)}`);
    await page.waitForSelector("#campaign-header .progress", { timeout: 30000 }).catch(() => {});
    const first = await progressOf(page);
    check(first !== null && first.total > 0, "campaign page shows its progress", JSON.stringify(first));
    console.log(`# following campaign ${campaignId}: ${JSON.stringify(first)}`);

    // 5. Progress moves while the page stays open (the poll), or the campaign is complete.
    const moved = await waitFor(async () => {
      const now = await progressOf(page);
      return now && (finished(now) > finished(first) || (now.total > 0 && finished(now) === now.total)) ? now : null;
    }, timeoutMs, 2000);
    check(Boolean(moved), "progress moves live (finished count increases or reaches total)",
      `${finished(first)} -> ${moved ? finished(moved) : "unchanged"} of ${first?.total}`);
    if (first && moved && finished(first) === first.total) console.log("# note: campaign was already complete; live movement not observed");

    const rawReady = await waitFor(async () => {
      const state = await figureState(page);
      return RAW_FIGURES.every((id) => state[id]?.dataPoints > 0 && state[id]?.svgPoints > 0) ? state : null;
    }, timeoutMs, 2000);
    const state = rawReady ?? (await figureState(page));
    for (const id of RAW_FIGURES) {
      check(state[id]?.dataPoints > 0 && state[id]?.svgPoints > 0, `${id} renders data points`,
        `${state[id]?.dataPoints ?? 0} in data, ${state[id]?.svgPoints ?? 0} drawn${state[id]?.note ? `; note: ${state[id].note}` : ""}`);
    }
    check(Object.values(state).every((s) => s.fitsWellFormed !== false), "every fitted curve is drawn from the served points (x and y of one length)",
      Object.entries(state).filter(([, s]) => s.fitPoints > 0).map(([id, s]) => `${id}: ${s.fitPoints}`).join(", ") || "no fit drawn yet");
    const curves = ["fig-1a", "fig-3-inset"].map((id) => state[id]?.fitPoints ?? 0);
    if (requireFits) check(curves.some((n) => n > 0), "Fig. 1a or the Fig. 3 inset draws a served fit curve", JSON.stringify(curves));
    else console.log(`# fit curve points drawn: fig-1a ${curves[0]}, fig-3-inset ${curves[1]}`);
    for (const id of FITTED_FIGURES) {
      const s = state[id] ?? {};
      if (requireFits) check(s.dataPoints > 0 && s.svgPoints > 0, `${id} renders fitted data`, s.note);
      else console.log(`# ${id}: ${s.dataPoints ?? 0} points${s.note ? `; ${s.note}` : ""}`);
    }
    const jobIds = await page.$$eval("#slurm-jobs .slurm-job", (rows) => rows.map((r) => r.dataset.jobId));
    if (process.env.EXPECT_SLURM_JOBS === "1") check(jobIds.length > 0, "campaign page lists its Slurm jobs", jobIds.join(", "));
    else console.log(`# Slurm jobs shown: ${jobIds.join(", ") || "none"}`);
    const grid = await page.locator("#grid .cell").count();
    check(first && grid === first.total, "grid shows one cell per run", `${grid} cells, ${first?.total} runs`);
    // The runs the fits left out and the crossover lines not found, each with a reason (or the
    // page says there are none).
    const exclusions = await page.evaluate(() => ({
      rows: [...document.querySelectorAll("#excluded-runs tr.excluded-run")].map((r) => r.querySelector(".reason")?.textContent ?? ""),
      runs: document.querySelector("#excluded-runs")?.textContent ?? "",
      lines: [...document.querySelectorAll("#lines-not-found tr.line-not-found")].map((r) => r.querySelector(".reason")?.textContent ?? ""),
      linesText: document.querySelector("#lines-not-found")?.textContent ?? "",
    }));
    check((exclusions.rows.length > 0 && exclusions.rows.every((r) => r.length > 0)) || /Every finished run entered the fits/.test(exclusions.runs),
      "campaign page lists the runs left out of the fits with their reasons (or says there are none)", exclusions.runs.slice(0, 300));
    check((exclusions.lines.length > 0 && exclusions.lines.every((r) => r.length > 0)) || /Every line was found and fitted/.test(exclusions.linesText),
      "campaign page lists the crossover lines not found with their reasons (or says all were)", exclusions.linesText.slice(0, 300));
    console.log(`# left out of the fits: ${exclusions.rows.length} runs; lines not found: ${exclusions.lines.length}`);

    // 6. Screenshot of the campaign page.
    await sleep(1500); // let Plotly finish its transitions
    await page.screenshot({ path: screenshotPath, fullPage: true });
    check(fs.existsSync(screenshotPath) && fs.statSync(screenshotPath).size > 10000, "screenshot saved", screenshotPath);

    // 7. A finished run's page shows its time series.
    const cell = page.locator('#grid .cell[data-status="done"], #grid .cell[data-status="converged"], #grid .cell[data-status="unconverged"]').first();
    if (await cell.count()) {
      await cell.click();
      const drawn = await waitFor(async () => {
        const s = await page.evaluate(() => ({
          mu: (document.querySelector("#series-mu .plot")?.data ?? []).reduce((n, t) => n + (t.x?.length ?? 0), 0),
          // The measured I and the wall speed V of every sample (engine 9), finite numbers.
          I: (document.querySelector("#series-I .plot")?.data ?? []).reduce((n, t) => n + (t.y ?? []).filter(Number.isFinite).length, 0),
          V: (document.querySelector("#series-V .plot")?.data ?? []).reduce((n, t) => n + (t.y ?? []).filter(Number.isFinite).length, 0),
          convergence: (document.querySelector("#convergence .plot")?.data ?? []).length,
        }));
        return s.mu > 0 ? s : null;
      }, 30000, 500);
      check(Boolean(drawn), "run page draws μ against strain", JSON.stringify(drawn));
      check(Boolean(drawn) && drawn.I === drawn.mu && drawn.V === drawn.mu, "run page draws the measured I and V at every sample", JSON.stringify(drawn));
      // The running mean ± error band the server computed (mu_running): band edges and the mean.
      check(Boolean(drawn) && drawn.convergence >= 3, "run page draws the served running mean of μ ± error", JSON.stringify(drawn));
      const note = await page.evaluate(() => document.querySelector("#steady-test-note")?.textContent ?? "");
      const steadyTestOff = process.env.STEADY_TEST_OFF === "1";
      check(steadyTestOff ? /truncation off: measured from transient_strain/.test(note) : note === "",
        steadyTestOff ? "run page says the steady-state test is off" : "run page has no steady-test note", note.trim());
    } else {
      check(false, "a finished run to open");
    }
    check(pageErrors.length === 0, "no uncaught errors in the page", pageErrors.join(" | "));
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
