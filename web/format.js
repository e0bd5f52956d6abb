// Number formatting for values with standard errors.

export function isNumber(value) {
  return typeof value === "number" && Number.isFinite(value);
}

// "0.2781 ± 0.0012": the error with two significant digits, the value to the same decimal.
// Typographic minus signs for display ("−0.5", "2.0e−3").
function minus(text) {
  return text.replace(/-/g, "−");
}

export function withError(value, error) {
  return minus(withErrorAscii(value, error));
}

function withErrorAscii(value, error) {
  if (!isNumber(value)) return "–";
  if (!isNumber(error) || error <= 0) return plain(value);
  const decimals = Math.max(0, 1 - Math.floor(Math.log10(error)));
  if (decimals > 8 || Math.abs(value) >= 1e5 || (Math.abs(value) < 1e-3 && value !== 0)) {
    return `${value.toExponential(2)} ± ${error.toExponential(1)}`;
  }
  return `${value.toFixed(decimals)} ± ${error.toFixed(decimals)}`;
}

export function plain(value, digits = 4) {
  return minus(plainAscii(value, digits));
}

function plainAscii(value, digits) {
  if (!isNumber(value)) return "–";
  if (Number.isInteger(value) && Math.abs(value) >= 1e5 && Math.abs(value) < 1e15) return value.toLocaleString("en-US");
  if (value !== 0 && (Math.abs(value) >= 1e5 || Math.abs(value) < 1e-3)) return value.toExponential(2);
  return Number(value.toPrecision(digits)).toString();
}

// Core-hours as the header and the refinement panel show them: whole above 10, two decimals
// above 0.1, two significant digits below; "?" when not known.
export function coreHours(hours) {
  if (hours == null) return "?";
  return hours >= 10 ? hours.toFixed(0) : hours >= 0.1 ? hours.toFixed(2) : hours.toPrecision(2);
}

export function escapeHtml(text) {
  return String(text ?? "").replace(/[&<>"']/g, (c) =>
    ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;" })[c]);
}
