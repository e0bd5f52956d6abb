// The statistics table (engine/schema/statistic_fields.hpp).
#include "engine/schema/statistic_fields.hpp"

#include <array>

namespace granular::engine::schema {
namespace {

using R = RunResults;

// The block average of the series of the same key, with its error.
StatisticField estimate(std::string_view key, std::string_view unit, std::string_view meaning, Estimate R::*member) {
  return {key, unit, meaning, member, nullptr, Reducer::mean_with_block_error, key};
}
// The same over the samples that have the count (a NaN sample has none).
StatisticField finite_estimate(std::string_view key, std::string_view unit, std::string_view meaning,
                               Estimate R::*member) {
  return {key, unit, meaning, member, nullptr, Reducer::finite_mean_with_block_error, key};
}
// A number with its reducer over the named series.
StatisticField reduced(std::string_view key, std::string_view unit, std::string_view meaning, double R::*member,
                       Reducer reducer, std::string_view series) {
  return {key, unit, meaning, nullptr, member, reducer, series};
}
StatisticField scalar(std::string_view key, std::string_view unit, std::string_view meaning, double R::*member,
                      Reducer reducer = Reducer::scalar) {
  return {key, unit, meaning, nullptr, member, reducer, ""};
}

const std::array kStatistics = {
    scalar("strain", "", "shear strain done, transient included", &R::strain),
    scalar("measuring_start_strain", "", "strain at which the flow was steady and measuring began",
           &R::measuring_start_strain),
    scalar("dt", "sqrt(m/P)", "time step", &R::dt),
    scalar("wall_mass", "m", "mass M_w of the top wall", &R::wall_mass),
    estimate("I", "", "measured inertial number (bulk velocity gradient x sqrt(m/P))", &R::I),
    estimate("I_lower", "", "measured I in the lower half of the bulk", &R::I_lower),
    estimate("I_upper", "", "measured I in the upper half of the bulk", &R::I_upper),
    estimate("mu", "", "mu = tau/P from the wall forces, mean of both walls", &R::mu),
    estimate("mu_top", "", "mu at the top wall", &R::mu_top),
    estimate("mu_bot", "", "mu at the bottom wall", &R::mu_bot),
    scalar("wall_imbalance", "", "mu_top - mu_bot over the window (0 in steady flow)", &R::wall_imbalance),
    scalar("wall_imbalance_err", "", "block-averaging error of wall_imbalance", &R::wall_imbalance_err),
    estimate("mu_bulk", "", "-sigma_xy/sigma_yy of the bulk's Love-Weber stress", &R::mu_bulk),
    estimate("phi", "", "packing fraction of the bulk", &R::phi),
    estimate("phi_cell", "", "packing fraction of the whole cell between the wall rows' centre lines", &R::phi_cell),
    estimate("phi_overlap_corrected", "", "packing fraction of the bulk, overlap lenses counted once",
             &R::phi_overlap_corrected),
    estimate("Z", "", "contacts per free grain, all grains", &R::Z),
    finite_estimate("Z_nr", "", "contacts per grain after rattler removal", &R::Z_nr),
    estimate("non_rattler_fraction", "", "share of grains that are not rattlers", &R::non_rattler_fraction),
    estimate("zeta", "", "sliding contacts per grain", &R::zeta),
    finite_estimate("zeta_fraction", "", "fraction of the contacts that slide (the paper's zeta)", &R::zeta_fraction),
    estimate("dZ", "", "distance to isostaticity (Maxwell count), all free grains", &R::dZ),
    finite_estimate("dZ_zeta_fraction", "", "dZ with zeta the fraction of sliding contacts (the seed's words), all free grains",
                    &R::dZ_zeta_fraction),
    estimate("Z_bulk", "", "contacts per bulk grain (wall-layer grains left out, rattlers in)", &R::Z_bulk),
    estimate("dZ_bulk", "", "Maxwell count on the bulk grains, rattlers in", &R::dZ_bulk),
    finite_estimate("dZ_bulk_zeta_fraction", "", "dZ_bulk with zeta the bulk's fraction of sliding contact ends",
                    &R::dZ_bulk_zeta_fraction),
    finite_estimate("Z_backbone", "", "contacts per bulk grain without rattlers", &R::Z_backbone),
    finite_estimate("dZ_backbone", "", "Maxwell count on the bulk grains without rattlers", &R::dZ_backbone),
    estimate("backbone_fraction", "", "share of bulk grains left after rattler removal", &R::backbone_fraction),
    estimate("dEk", "P d^2", "fluctuating kinetic energy per grain", &R::dEk),
    finite_estimate("dEk_rot", "P d^2",
                    "fluctuating rotational kinetic energy per grain, about the mean flow's rotation -gamma_dot/2",
                    &R::dEk_rot),
    estimate("Ep", "P d^2", "elastic energy per grain", &R::Ep),
    reduced("dEp", "P d^2", "standard deviation of Ep in time", &R::dEp, Reducer::time_standard_deviation, "Ep"),
    reduced("dEp_err", "P d^2", "error of dEp (blocking of the squared deviations)", &R::dEp_err,
            Reducer::time_standard_deviation_error, "Ep"),
    estimate("dEp_grains", "P d^2", "standard deviation of the elastic energy over the grains, per sample", &R::dEp_grains),
    reduced("dEp_blocks", "P d^2", "standard deviation of the 1-strain block means of Ep", &R::dEp_blocks,
            Reducer::strain_block_standard_deviation, "Ep"),
    estimate("H", "d", "gap between the wall rows", &R::H),
    reduced("dH", "d", "standard deviation of H in time", &R::dH, Reducer::time_standard_deviation, "H"),
    reduced("dH_err", "d", "error of dH (blocking of the squared deviations)", &R::dH_err,
            Reducer::time_standard_deviation_error, "H"),
    scalar("dEg", "P d^2", "P W dH / N", &R::dEg),
    scalar("dGamma", "", "std of the local shear rate / shear rate", &R::dGamma, Reducer::histogram),
    scalar("dGamma_kappa1p5", "", "dGamma with the coarse-graining width kappa = 1.5 d", &R::dGamma_kappa1p5,
           Reducer::histogram),
    scalar("dGamma_kappa2", "", "dGamma with the coarse-graining width kappa = 2 d", &R::dGamma_kappa2, Reducer::histogram),
    scalar("dGamma_mean_rate", "", "std of the local shear rate / the record's mean bulk shear rate, every sample in",
           &R::dGamma_mean_rate, Reducer::histogram),
    scalar("dGamma_displacement", "",
           "dGamma with each grain's velocity its x displacement since the previous sample / the time between them",
           &R::dGamma_displacement, Reducer::histogram),
    scalar("dGamma_displacement_mean_rate", "",
           "dGamma_displacement over the record's mean bulk rate of those velocities, every sample in",
           &R::dGamma_displacement_mean_rate, Reducer::histogram),
    scalar("slip", "", "share of V not taken up by the bulk (slip_bottom + slip_top)", &R::slip),
    reduced("slip_bottom", "", "velocity jump at the bottom wall / V", &R::slip_bottom, Reducer::block_mean, "slip_bottom"),
    reduced("slip_top", "", "velocity jump at the top wall / V", &R::slip_top, Reducer::block_mean, "slip_top"),
    scalar("wall_speed_factor", "", "final V over I_target H sqrt(P/m): the rate corrections and the rate hold (1: none)",
           &R::wall_speed_factor),
    scalar("wall_pressure_ratio", "", "<P_wall>/P", &R::wall_pressure_ratio),
    scalar("overlap_max", "", "deepest sampled contact overlap / smaller radius", &R::overlap_max),
    scalar("overlap_mean", "", "mean sampled contact overlap / smaller radius", &R::overlap_mean),
    scalar("energy_balance_residual", "", "(W_walls + W_rate_hold - D - dE)/W_walls over the window", &R::energy_balance_residual),
};

constexpr std::array kSamples = {
    SampleField{"strain", &Sample::strain}, SampleField{"mu", &Sample::mu}, SampleField{"mu_bulk", &Sample::mu_bulk},
    SampleField{"phi", &Sample::phi},       SampleField{"Z", &Sample::Z},   SampleField{"H", &Sample::H},
    SampleField{"Ek", &Sample::Ek},         SampleField{"Ep", &Sample::Ep},   SampleField{"I", &Sample::I},
    SampleField{"V", &Sample::V},
};

}  // namespace

std::span<const StatisticField> statistic_fields() { return kStatistics; }

const StatisticField* find_statistic(std::string_view key) {
  for (const StatisticField& field : kStatistics)
    if (field.key == key) return &field;
  return nullptr;
}

std::string_view reducer_name(Reducer reducer) {
  switch (reducer) {
    case Reducer::mean_with_block_error: return "mean_with_block_error";
    case Reducer::finite_mean_with_block_error: return "finite_mean_with_block_error";
    case Reducer::block_mean: return "block_mean";
    case Reducer::time_standard_deviation: return "time_standard_deviation";
    case Reducer::time_standard_deviation_error: return "time_standard_deviation_error";
    case Reducer::strain_block_standard_deviation: return "strain_block_standard_deviation";
    case Reducer::histogram: return "histogram";
    case Reducer::scalar: return "scalar";
  }
  return "scalar";
}
std::span<const SampleField> sample_fields() { return kSamples; }

}  // namespace granular::engine::schema
