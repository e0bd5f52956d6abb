#include "engine/run/preparation.hpp"

#include <cmath>
#include <sstream>

#include "engine/checkpoint/archive.hpp"
#include "engine/checkpoint/system_fields.hpp"
#include "engine/dynamics/integrator.hpp"
#include "engine/run/state_fields.hpp"
#include "engine/schema/parameter_fields.hpp"

namespace granular::engine::run {

bool at_rest(const System& system) {
  const double load = system.constants.pressure * system.constants.width;
  const double kinetic_per_grain = translational_kinetic_energy(system) / system.grains();
  return kinetic_per_grain < kRestKineticEnergy && std::abs(system.top.vy) < kRestWallSpeed &&
         std::abs(system.top.force_y / load - 1.0) < kRestLoadTolerance;
}

bool preparation_over(const System& system, std::uint64_t preparation_steps) {
  const auto check_every = static_cast<std::uint64_t>(std::ceil(kRestCheckTime / system.constants.dt));
  return preparation_steps % check_every == 0 && (at_rest(system) || system.time >= kMaxPreparationTime);
}

std::vector<std::byte> packing_blob(PreparedPacking packing) {
  checkpoint::KeyedWriter w;
  keyed_packing_fields(w, packing);
  return w.finish(checkpoint::Kind::prepared_packing);
}

PreparedPacking read_packing(std::span<const std::byte> blob) {
  checkpoint::Reader body(blob, checkpoint::Kind::prepared_packing);
  PreparedPacking packing;
  if (body.version() == checkpoint::kPositionalFormatVersion) {
    read_format9_parameters(body, packing.made_for);
    body(packing.system);
    body(packing.built_height);
    body(packing.preparation_steps);
    body.expect_end();
    return packing;
  }
  checkpoint::KeyedReader keyed(body);
  keyed_packing_fields(keyed, packing);
  keyed.expect_every_entry_read();
  return packing;
}

void check_same_preparation(const RunParameters& made_for, const RunParameters& parameters, const char* what) {
  for (const schema::ParameterField& field : schema::parameter_fields()) {
    if (!field.preparation) continue;
    const double was = schema::value_of(field, made_for), is = schema::value_of(field, parameters);
    if (was == is) continue;
    std::ostringstream out;
    out << what << ": made with " << field.name << " = " << was << ", this run has " << is;
    throw CheckpointError(out.str());
  }
}

}  // namespace granular::engine::run
