// The seed's readings (analysis/readings.hpp): each replaces exactly its statistic with the
// stored key it names, leaves every other statistic alone, and an unknown reading is refused
// with the readings there are.
#include "analysis/readings.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace granular::analysis {
namespace {

engine::RunResults results_with_every_reading() {
  engine::RunResults r;
  r.phi = {0.80, 1e-3};
  r.phi_cell = {0.77, 1e-3};
  r.phi_overlap_corrected = {0.79, 1e-3};
  r.dZ = {0.30, 1e-2};
  r.dZ_zeta_fraction = {0.11, 1e-2};
  r.dZ_bulk = {0.23, 1e-2};
  r.dZ_bulk_zeta_fraction = {0.04, 1e-2};
  r.dEp = 2e-3;
  r.dEp_grains = {5e-3, 1e-4};
  r.dEp_blocks = 7e-4;
  r.dEk = {3e-4, 3e-6};
  r.dEk_rot = {1e-4, 4e-6};
  r.dGamma = 2.5;
  r.dGamma_displacement = 0.9;
  return r;
}

TEST(Readings, EachReplacesItsStatisticByItsKeyAndNothingElse) {
  const engine::RunResults r = results_with_every_reading();
  RunPoint ours;
  ours.phi = r.phi;
  ours.dZ = r.dZ;
  ours.dZ_bulk = r.dZ_bulk;
  ours.dEp = r.dEp;
  ours.dEk = r.dEk;
  ours.dGamma = r.dGamma;
  for (const Reading& reading : readings()) {
    RunPoint point = ours;
    apply_readings(point, r, {&reading});
    const std::string statistic = reading.statistic, key = reading.key;
    SCOPED_TRACE(statistic + "=" + key);
    const double want_phi = key == "phi_cell" ? 0.77 : key == "phi_overlap_corrected" ? 0.79 : 0.80;
    EXPECT_EQ(point.phi.mean, want_phi);
    EXPECT_EQ(point.dZ.mean, key == "dZ_zeta_fraction" ? 0.11 : 0.30);
    EXPECT_EQ(point.dZ_bulk.mean, key == "dZ_bulk_zeta_fraction" ? 0.04 : 0.23);
    EXPECT_EQ(point.dEp, key == "dEp_grains" ? 5e-3 : key == "dEp_blocks" ? 7e-4 : 2e-3);
    EXPECT_EQ(point.dEk.mean, key == "dEk_total" ? 3e-4 + 1e-4 : 3e-4);
    EXPECT_EQ(point.dEk.error, key == "dEk_total" ? std::hypot(3e-6, 4e-6) : 3e-6);
    EXPECT_EQ(point.dGamma, key == "dGamma_displacement" ? 0.9 : 2.5);
  }
}

TEST(Readings, TheTotalKineticEnergyIsTranslationalPlusRotationalWithErrorsInQuadrature) {
  engine::RunResults r = results_with_every_reading();
  RunPoint point;
  apply_readings(point, r, {&reading_named("dEk=dEk_total")});
  EXPECT_DOUBLE_EQ(point.dEk.mean, 4e-4);
  EXPECT_DOUBLE_EQ(point.dEk.error, 5e-6);
  // A run measured without rotational_energy has no total: NaN, not δE_k alone.
  r.dEk_rot = {};
  apply_readings(point, r, {&reading_named("dEk=dEk_total")});
  EXPECT_TRUE(std::isnan(point.dEk.mean));
}

TEST(Readings, AnUnknownReadingIsRefusedWithTheReadingsThereAre) {
  EXPECT_EQ(std::string(reading_named("phi=phi_cell").key), "phi_cell");
  try {
    reading_named("phi=phi_bulk");
    FAIL() << "an unknown reading was accepted";
  } catch (const std::invalid_argument& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("phi=phi_bulk"), std::string::npos) << message;
    EXPECT_NE(message.find("dEp=dEp_grains"), std::string::npos) << message;
  }
  EXPECT_THROW(reading_named("phi_cell"), std::invalid_argument);
}

}  // namespace
}  // namespace granular::analysis
