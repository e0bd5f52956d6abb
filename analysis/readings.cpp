#include "analysis/readings.hpp"

#include <array>
#include <cmath>
#include <stdexcept>

namespace granular::analysis {
namespace {

const std::array<Reading, 8> kReadings{{
    // "ζ the fraction of sliding contacts": ζ = N_sliding / N_contacts, not per grain.
    {"dZ", "dZ_zeta_fraction", "zeta the fraction of sliding contacts",
     [](RunPoint& p, const engine::RunResults& r) { p.dZ = r.dZ_zeta_fraction; }},
    {"dZ_bulk", "dZ_bulk_zeta_fraction", "zeta the fraction of sliding contacts",
     [](RunPoint& p, const engine::RunResults& r) { p.dZ_bulk = r.dZ_bulk_zeta_fraction; }},
    // "Reduced packing fraction φc − φ": the seed does not say over which region, nor how an
    // overlap is counted.
    {"phi", "phi_cell", "packing fraction (of the cell, walls to wall)",
     [](RunPoint& p, const engine::RunResults& r) { p.phi = r.phi_cell; }},
    {"phi", "phi_overlap_corrected", "packing fraction (overlap lenses counted once)",
     [](RunPoint& p, const engine::RunResults& r) { p.phi = r.phi_overlap_corrected; }},
    // "δE_p": the seed's "typical variation" of the energy stored between plastic events.
    {"dEp", "dEp_grains", "the spread of E_p over the grains",
     [](RunPoint& p, const engine::RunResults& r) { p.dEp = r.dEp_grains.mean; }},
    {"dEp", "dEp_blocks", "the spread of E_p over 1-strain blocks",
     [](RunPoint& p, const engine::RunResults& r) { p.dEp = r.dEp_blocks; }},
    // "The average fluctuating kinetic energy per grain (related to the so-called granular
    // temperature)": the seed does not say translational only. dEk_total is no stored key but
    // δE_k + δE_k,rot (dEk + dEk_rot), their errors added in quadrature; NaN for a run measured
    // without rotational_energy.
    {"dEk", "dEk_total", "the fluctuating kinetic energy, translational and rotational",
     [](RunPoint& p, const engine::RunResults& r) {
       p.dEk = {r.dEk.mean + r.dEk_rot.mean, std::hypot(r.dEk.error, r.dEk_rot.error)};
     }},
    // "u_i the horizontal velocity of grain i at time t": read as the velocity between two saved
    // snapshots (NaN for a run measured without gamma_displacement).
    {"dGamma", "dGamma_displacement",
     "Gamma from each grain's displacement since the previous sample",
     [](RunPoint& p, const engine::RunResults& r) { p.dGamma = r.dGamma_displacement; }},
}};

}  // namespace

std::span<const Reading> readings() { return kReadings; }

const Reading& reading_named(const std::string& text) {
  std::string known;
  for (const Reading& reading : kReadings) {
    const std::string name = std::string(reading.statistic) + "=" + reading.key;
    if (name == text) return reading;
    known += (known.empty() ? "" : ", ") + name;
  }
  throw std::invalid_argument("reading " + text + ": not one of the seed's readings (" + known +
                              ")");
}

void apply_readings(RunPoint& point, const engine::RunResults& results,
                    const std::vector<const Reading*>& chosen) {
  for (const Reading* reading : chosen) reading->apply(point, results);
}

}  // namespace granular::analysis
