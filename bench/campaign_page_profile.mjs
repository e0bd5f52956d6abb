// The campaign page's first paint, profiled: navigation to the header and the grid (the paint
// marks of web/tests/campaign_page.test.mjs), the API resource timings, and the main thread's
// self time per function (CDP Profiler) until the grid painted. A bench tool, not a test.
//
//   node bench/campaign_page_profile.mjs BASE_URL TOKEN CAMPAIGN      (CHROMIUM=/usr/bin/chromium)
import { chromium } from "../web/node_modules/playwright-core/index.mjs";
const [base, token, id] = process.argv.slice(2);
const browser = await chromium.launch({ executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium", headless: true, args: ["--no-sandbox", "--disable-gpu"] });
const page = await browser.newPage({ viewport: { width: 1360, height: 900 } });
await page.addInitScript((t) => sessionStorage.setItem("granular.token", t), token);
await page.goto(`${base}/#/none`); await page.waitForLoadState("networkidle");
const t0 = Date.now(); page.on("pageerror", (e) => console.log("pageerror", e.message)); page.on("console", (m) => console.log("console", m.text()));
const log = [];
page.on("request", (r) => { if (r.url().includes("/api/campaigns/")) log.push([Date.now() - t0, "req", r.url().replace(base, "")]); });
page.on("response", (r) => { if (r.url().includes("/api/campaigns/")) log.push([Date.now() - t0, "resp " + r.status(), r.url().replace(base, "")]); });
page.on("requestfinished", (r) => { if (r.url().includes("/api/campaigns/")) log.push([Date.now() - t0, "done", r.url().replace(base, "")]); });
const cdp = await page.context().newCDPSession(page);
await cdp.send("Profiler.enable"); await cdp.send("Profiler.setSamplingInterval", { interval: 500 }); await cdp.send("Profiler.start");
const tEval = Date.now() - t0;
await page.evaluate((hash) => {
  const start = performance.now(); window.__start = start; const marks = (window.__m = {});
  const painted = (n) => requestAnimationFrame(() => setTimeout(() => { marks[n] = performance.now() - start; }, 0));
  const seen = new Set();
  new MutationObserver(() => {
    const p = document.querySelector("#campaign-header .progress");
    if (p && !seen.has("header")) { seen.add("header"); painted("header"); }
    const cells = Number(p?.dataset.total ?? -1);
    if (cells > 0 && !seen.has("grid") && Number(document.querySelector("#grid")?.dataset.cells ?? document.querySelectorAll("#grid .cell").length) === cells) { seen.add("grid"); painted("grid"); }
  }).observe(document.body, { subtree: true, childList: true, attributes: true });
  location.hash = hash;
}, `#/campaign/${id}`);
await page.waitForFunction(() => window.__m?.grid !== undefined, null, { timeout: 120000, polling: 200 });
const { profile } = await cdp.send("Profiler.stop");
console.log("marks", JSON.stringify(await page.evaluate(() => window.__m)), "evaluate at", tEval);
console.log(JSON.stringify(await page.evaluate(() => performance.getEntriesByType("resource").filter((e) => e.name.includes("/api/campaigns/")).map((e) => [e.name.split("/api")[1].slice(0, 30), Math.round(e.fetchStart - window.__start), Math.round(e.responseStart - window.__start), Math.round(e.responseEnd - window.__start)]))));
for (const l of log) console.log(l.join(" "));
const self = new Map(); const dt = profile.timeDeltas; const byId = new Map(profile.nodes.map((n) => [n.id, n]));
const counts = new Map(); profile.samples.forEach((s, i) => counts.set(s, (counts.get(s) ?? 0) + (dt[i] ?? 0)));
for (const [nid, us] of counts) { const n = byId.get(nid); const k = `${n.callFrame.functionName || "(anon)"} ${n.callFrame.url.split("/").pop()}:${n.callFrame.lineNumber}`; self.set(k, (self.get(k) ?? 0) + us); }
[...self.entries()].sort((a, b) => b[1] - a[1]).slice(0, 20).forEach(([k, us]) => console.log((us / 1000).toFixed(0).padStart(7), "ms", k));
await browser.close();
