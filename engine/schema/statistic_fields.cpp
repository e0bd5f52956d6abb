// The statistics table (engine/schema/statistic_fields.hpp).
#include "engine/schema/statistic_fields.hpp"

#include <array>

namespace granular::engine::schema {
namespace {

using R = RunResults;

StatisticField estimate(std::string_view key, std::string_view unit, std::string_view meaning, Estimate R::*member) {
  return {key, unit, meaning, member, nullptr};
}
StatisticField scalar(std::string_view key, std::string_view unit, std::string_view meaning, double R::*member) {
  return {key, unit, meaning, nullptr, member};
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
    estimate("Z", "", "contacts per free grain, all grains", &R::Z),
    estimate("Z_nr", "", "contacts per grain after rattler removal", &R::Z_nr),
    estimate("non_rattler_fraction", "", "share of grains that are not rattlers", &R::non_rattler_fraction),
    estimate("zeta", "", "sliding contacts per grain", &R::zeta),
    estimate("dZ", "", "distance to isostaticity (Maxwell count), all free grains", &R::dZ),
    estimate("Z_bulk", "", "contacts per bulk grain (wall-layer grains left out, rattlers in)", &R::Z_bulk),
    estimate("dZ_bulk", "", "Maxwell count on the bulk grains, rattlers in", &R::dZ_bulk),
    estimate("Z_backbone", "", "contacts per bulk grain without rattlers", &R::Z_backbone),
    estimate("dZ_backbone", "", "Maxwell count on the bulk grains without rattlers", &R::dZ_backbone),
    estimate("backbone_fraction", "", "share of bulk grains left after rattler removal", &R::backbone_fraction),
    estimate("dEk", "P d^2", "fluctuating kinetic energy per grain", &R::dEk),
    estimate("Ep", "P d^2", "elastic energy per grain", &R::Ep),
    scalar("dEp", "P d^2", "standard deviation of Ep in time", &R::dEp),
    scalar("dEp_err", "P d^2", "error of dEp (blocking of the squared deviations)", &R::dEp_err),
    estimate("H", "d", "gap between the wall rows", &R::H),
    scalar("dH", "d", "standard deviation of H in time", &R::dH),
    scalar("dH_err", "d", "error of dH (blocking of the squared deviations)", &R::dH_err),
    scalar("dEg", "P d^2", "P W dH / N", &R::dEg),
    scalar("dGamma", "", "std of the local shear rate / shear rate", &R::dGamma),
    scalar("slip", "", "share of V not taken up by the bulk (slip_bottom + slip_top)", &R::slip),
    scalar("slip_bottom", "", "velocity jump at the bottom wall / V", &R::slip_bottom),
    scalar("slip_top", "", "velocity jump at the top wall / V", &R::slip_top),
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
std::span<const SampleField> sample_fields() { return kSamples; }

}  // namespace granular::engine::schema
