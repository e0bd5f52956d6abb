// Hash router and the 2-second poll that keeps the shown page live.
import { createListView } from "./views/list.js";
import { createCampaignView } from "./views/campaign.js";
import { createRunView } from "./views/run.js";
import { loadSchema } from "./schema.js";

const POLL_MS = 2000;
const root = document.getElementById("view");
// A build made with cmake alone has no web/node_modules: say so instead of drawing empty figures.
document.getElementById("missing-plotly").hidden = typeof window.Plotly !== "undefined";
const status = document.getElementById("live-status");

let view = null;
let timer = null;
let generation = 0; // bumps on navigation so a stale poll never draws into the new page

function route() {
  const [, kind, id] = location.hash.match(/^#\/(campaign|run)\/(.+)$/) ?? [];
  const decoded = id ? decodeURIComponent(id) : "";
  if (kind === "campaign") return createCampaignView(root, decoded);
  if (kind === "run") return createRunView(root, decoded);
  return createListView(root);
}

async function poll(mine) {
  try {
    await view.refresh();
    if (mine !== generation) return;
    status.textContent = `live · updated ${new Date().toLocaleTimeString()}`;
    status.className = "live ok";
  } catch (error) {
    if (mine !== generation) return;
    status.textContent = error.status ? `error ${error.status}: ${error.message}` : `server unreachable (${error.message}); retrying`;
    status.className = "live bad";
  }
  if (mine === generation) timer = setTimeout(() => poll(mine), POLL_MS);
}

function navigate() {
  clearTimeout(timer);
  view?.dispose();
  generation += 1;
  view = route();
  window.scrollTo(0, 0);
  poll(generation);
}

// The views read the server's tables (status names and kinds, statistics, defaults): they are
// fetched once before the first view, and asked for again until the server answers.
async function start() {
  for (;;) {
    try {
      await loadSchema();
      break;
    } catch (error) {
      status.textContent = error.status ? `error ${error.status}: ${error.message}` : `server unreachable (${error.message}); retrying`;
      status.className = "live bad";
      await new Promise((resolve) => setTimeout(resolve, POLL_MS));
    }
  }
  window.addEventListener("hashchange", navigate);
  navigate();
}

start();
