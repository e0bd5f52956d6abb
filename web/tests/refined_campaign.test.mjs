// The campaign page of a refined campaign (issue 25) in headless Chromium: Fig. 5 carries each
// target crossing's bracket [I_low, I_high] and its located I* (in Plotly's data and in the SVG),
// its caption names the runs the refinement added, and the grid marks those runs with which
// target they serve, the bracket they narrow and their predicted cost. Plain node script; exit
// code 0 = every check passed. tests/e2e/dashboard_browser_test.cpp seeds such a campaign.
//
//   node web/tests/refined_campaign.test.mjs BASE_URL TOKEN CAMPAIGN
//
// SCREENSHOT (optional): where to save a PNG of the refinement panel, the grid and Fig. 5.
import { chromium } from "playwright-core";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";

const baseUrl = (process.argv[2] ?? "http://127.0.0.1:8080").replace(/\/$/, "");
const token = process.argv[3] ?? "";
const campaign = process.argv[4] ?? "1";

let passed = 0;
let failed = 0;
function check(condition, what, detail = "") {
  if (condition) passed += 1;
  else failed += 1;
  console.log(`${condition ? "ok" : "not ok"} - ${what}${detail ? ` (${detail})` : ""}`);
  return condition;
}

async function main(context) {
  const page = await context.newPage();
  const errors = [];
  page.on("pageerror", (error) => errors.push(error.message));
  await page.addInitScript((t) => sessionStorage.setItem("granular.token", t), token);
  await page.goto(`${baseUrl}/#/campaign/${encodeURIComponent(campaign)}`);
  await page.waitForFunction(() => document.querySelector("[data-drawn-revision]") !== null, null, { timeout: 60000, polling: 200 });

  // Fig. 5 of the campaign's one μp.
  const figure = await page.evaluate(() => {
    const card = document.querySelector("#figures-5 figure.card");
    const plot = card?.querySelector(".plot");
    const traces = plot?.data ?? [];
    const of = (kind) => traces.filter((t) => t.refinement === kind);
    return {
      id: card?.id,
      brackets: of("bracket").map((t) => ({ x: t.x, y: t.y })),
      located: of("located").map((t) => ({ x: t.x, y: t.y, err: t.error_y?.array })),
      svgTraces: plot?.querySelectorAll(".scatterlayer .trace").length ?? 0,
      dataTraces: traces.length,
      caption: card?.querySelector(".refine-caption")?.textContent ?? "",
    };
  });
  const segment = figure.brackets[0];
  check(figure.brackets.length === 1 && segment.x.length === 3 && segment.x[0] === segment.x[1] && segment.y[0] < segment.y[1],
    "Fig. 5 carries the isostatic bracket as a vertical segment [I_low, I_high] at S", JSON.stringify(figure.brackets));
  const located = figure.located[0];
  check(located && located.y[0] > segment.y[0] && located.y[0] < segment.y[1] && located.err[0] > 0,
    "Fig. 5 carries the located I* with its error, inside the bracket", JSON.stringify(figure.located));
  check(figure.svgTraces === figure.dataTraces && figure.dataTraces >= 2, "every trace of Fig. 5 is drawn in the SVG",
    `${figure.svgTraces} of ${figure.dataTraces}`);
  check(/Added by refinement \(2 runs; marked in the grid\): isostatic: S=100 I=/.test(figure.caption),
    "Fig. 5's caption names the runs the refinement added", figure.caption);

  // The grid: the two added runs marked, each with why; the grid's own runs not.
  const grid = await page.evaluate(() => ({
    cells: document.querySelectorAll("#grid .cell").length,
    marked: [...document.querySelectorAll("#grid .cell.refined")].map((c) => ({ target: c.dataset.refineTarget, title: c.title, status: c.dataset.status })),
    legend: document.querySelector("#grid-legend .refined-key") !== null,
    panel: !document.querySelector("#refine-panel").hidden,
  }));
  check(grid.cells === 4 && grid.marked.length === 2, "the grid marks the 2 runs the refinement added of its 4",
    `${grid.marked.length} of ${grid.cells}`);
  check(grid.marked.every((m) => m.target === "isostatic" && /added by refinement for isostatic at S=100: narrows the bracket \[[^\]]+\]; predicted [0-9.e−-]+ core-hours/.test(m.title)),
    "each marked run's tooltip says its target, the bracket it narrows and its predicted cost", grid.marked.map((m) => m.title.split("\n")[1]).join(" | "));
  check(grid.marked.some((m) => m.status === "pending") && grid.marked.some((m) => m.status === "converged"),
    "a finished and a pending added run are both marked", grid.marked.map((m) => m.status).join(", "));
  check(grid.legend && grid.panel, "the grid's legend explains the mark and the Refinement panel shows");
  check(errors.length === 0, "no uncaught errors in the page", errors.join(" | "));

  if (process.env.SCREENSHOT) {
    await page.evaluate(() => {
      // Only what this test is about: the refinement panel, the grid and Fig. 5.
      for (const panel of document.querySelectorAll("main > section.panel, #app > section.panel, section.panel"))
        if (!panel.querySelector("#refine, #grid, #figures-5")) panel.style.display = "none";
      for (const card of document.querySelectorAll("#figures > figure")) card.style.display = "none";
      for (const details of document.querySelectorAll("#refine details")) details.open = true;
    });
    await page.screenshot({ path: process.env.SCREENSHOT, fullPage: true });
    console.log(`# screenshot: ${process.env.SCREENSHOT}`);
  }
  await page.close();
}

const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), "granular-chromium-"));
const context = await chromium.launchPersistentContext(userDataDir, {
  executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
  headless: true,
  viewport: { width: 1360, height: 900 },
  args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync"],
});
try {
  await main(context);
} catch (error) {
  check(false, "test ran to the end", error.stack ?? String(error));
} finally {
  await context.close();
  fs.rmSync(userDataDir, { recursive: true, force: true });
}
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed === 0 && passed > 0 ? 0 : 1);
