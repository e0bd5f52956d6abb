// Dashboard screenshots of the paper's figures (Figs. 1-5) for docs/results/validation.md: the
// campaign page of a running `granular serve`, one PNG per figure card (and the Refinement panel
// of a refined campaign, refine-panel.png).
//
//   node docs/results/data/validation/screenshots.mjs URL CAMPAIGN_ID OUT_DIR
//   (e.g. granular serve --db copy.db --jobs 0 --port 8123, then
//    node docs/results/data/validation/screenshots.mjs http://127.0.0.1:8123 <id> docs/results/img)
//
// Runs from the repository root with web/node_modules installed (cd web && npm ci);
// CHROMIUM names the browser (default /usr/bin/chromium). Waits until every figure card has
// drawn (or says why not) before taking the pictures.
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { createRequire } from "node:module";

const require = createRequire(path.resolve("web/package.json"));
const { chromium } = require("playwright-core");

const [baseUrl, campaignId, outDir] = process.argv.slice(2);
if (!baseUrl || !campaignId || !outDir) {
  console.error("usage: node docs/results/data/validation/screenshots.mjs URL CAMPAIGN_ID OUT_DIR");
  process.exit(2);
}
fs.mkdirSync(outDir, { recursive: true });

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));
const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), "granular-shots-"));
const context = await chromium.launchPersistentContext(userDataDir, {
  executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
  headless: true,
  viewport: { width: 1360, height: 900 },
  args: ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking"],
});
try {
  const page = context.pages()[0] ?? (await context.newPage());
  await page.goto(`${baseUrl}/#/campaign/${encodeURIComponent(campaignId)}`, { timeout: 120000 });
  // Every card has a plot with SVG in it, or a note saying why it has none; the fits may take
  // a minute on a cold server.
  const deadline = Date.now() + 300000;
  let cards = [];
  while (Date.now() < deadline) {
    cards = await page.evaluate(() => [...document.querySelectorAll(".card")].map((card) => ({
      id: card.id,
      drawn: Boolean(card.querySelector(".plot .main-svg")) || Boolean(card.querySelector(".note")?.textContent),
    })));
    if (cards.length > 0 && cards.every((c) => c.drawn) && cards.some((c) => c.id.startsWith("fig-5"))) break;
    await sleep(2000);
  }
  await sleep(1500); // Plotly's transitions
  // A refined campaign's Refinement panel (budget, each target per column, the added runs).
  if (await page.locator("#refine-panel").isVisible()) {
    const file = path.join(outDir, "refine-panel.png");
    await page.locator("#refine-panel").screenshot({ path: file });
    console.log(file);
  }
  for (const { id, drawn } of cards) {
    if (!id.startsWith("fig-")) continue;
    const file = path.join(outDir, `${id}.png`);
    await page.locator(`#${id}`).screenshot({ path: file });
    console.log(`${file}${drawn ? "" : " (not drawn within 5 minutes)"}`);
  }
} finally {
  await context.close();
  fs.rmSync(userDataDir, { recursive: true, force: true });
}
