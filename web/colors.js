// Colours and marker symbols shared by all figures.
import { statusKind } from "./schema.js";

// The paper colours S from red (small, S = 20) to pink (large, S = 2e4) along the spectrum.
// The position is logarithmic in S between the campaign's smallest and largest stiffness.
export function stiffnessColour(S, allS) {
  const logs = allS.filter((s) => s > 0).map(Math.log);
  const lo = Math.min(...logs);
  const hi = Math.max(...logs);
  const t = hi > lo ? (Math.log(S) - lo) / (hi - lo) : 0;
  const hue = 320 * t;
  // Yellows and greens read badly on white at the same lightness as reds: darken them.
  const lightness = hue > 40 && hue < 170 ? 38 : 48;
  return `hsl(${hue.toFixed(0)}, 85%, ${lightness}%)`;
}

// The paper: circles for frictionless grains, squares for frictional ones; further μp get
// further symbols.
const SYMBOLS = ["circle", "square", "diamond", "triangle-up", "triangle-down", "pentagon", "star", "hexagon"];

export function frictionSymbol(muP, allMuP) {
  const sorted = [...new Set(allMuP)].sort((a, b) => a - b);
  return SYMBOLS[Math.max(0, sorted.indexOf(muP)) % SYMBOLS.length];
}

// One colour per kind of run status (the server's run_statuses[].kind, web/schema.js): two
// statuses of one kind look alike; a status of a kind not listed here is drawn neutral.
export const STATUS_KIND_COLOURS = {
  waiting: "#d5d9de",
  working: "#4a90d9",
  within_tolerance: "#3aa655",
  short_of_tolerance: "#e0a526",
  failure: "#d64541",
  at_bound: "#9b59b6", // stopped at the contact law's validity bound: physics, not a failure
  withdrawn: "#8a8f96",
};

export function statusColour(status) {
  return STATUS_KIND_COLOURS[statusKind(status)] ?? "#b0b4ba";
}

// Fig. 5 of the paper: isostatic line green triangles, δE_k = δE_p yellow circles,
// δE_p = δE_g violet diamonds, Γ̇ tails blue squares; μ = 2μc red diamonds (appendix).
export const CROSSOVER_STYLE = {
  isostatic: { label: "isostatic δZ = 0", colour: "#2e9b3e", symbol: "triangle-up" },
  dEk_eq_dEp: { label: "δE_k = δE_p", colour: "#d9a400", symbol: "circle" },
  dEp_eq_dEg: { label: "δE_p = δE_g", colour: "#8a3ab9", symbol: "diamond" },
  gamma_tails: { label: "Γ̇ tails end (weight beyond 3σ = 2× Gaussian)", colour: "#2a6fdb", symbol: "square" },
  mu_eq_2muc: { label: "μ = 2μc", colour: "#d62728", symbol: "diamond-tall" },
};
