#pragma once
// One shear-cell run: build the cell, prepare under P, shear at the target I, measure, stop
// when converged. The caller drives it in chunks of steps (to show progress, checkpoint, or
// stop); the chunking never changes the result.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <vector>

#include "engine/parameters.hpp"
#include "engine/results.hpp"

namespace granular::engine {

struct Progress {
  Phase phase = Phase::preparing;
  RunStatus status = RunStatus::running;
  double strain = 0;         // shear strain so far
  double target_strain = 0;  // the strain at which the run stops at the latest (max_strain)
  std::uint64_t steps = 0;   // all steps, preparation included
  double mu = 0, mu_err = 0; // current estimate (NaN before the first samples)
};

class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Simulation {
 public:
  // Validates the parameters (ParameterError), builds the cell and places the grains.
  explicit Simulation(const RunParameters& parameters);
  // Starts shear from a packing prepared by another run with the same preparation fields
  // (engine/schema/parameter_fields.hpp, preparation_text in engine/identity.hpp); throws
  // CheckpointError naming the first field that differs.
  Simulation(const RunParameters& parameters, std::span<const std::byte> prepared_packing);
  static Simulation restore(std::span<const std::byte> checkpoint);  // throws CheckpointError
  // Warm start along I: starts this run's shear from the sheared end state of another run (a
  // checkpoint of it, normally its neighbour in I) with every velocity rescaled to this run's I
  // (engine/dynamics/rescale_shear.hpp) and the source's wall-slip correction of V kept. The run
  // then goes through its own transient (the truncation of its record decides where measuring starts)
  // from strain 0. Throws CheckpointError if the blob does not restore, has not been sheared, or
  // was made with another value of a preparation field (named).
  static Simulation warm_start(const RunParameters& parameters, std::span<const std::byte> sheared_end_state);

  Simulation(Simulation&&) noexcept;
  Simulation& operator=(Simulation&&) noexcept;
  ~Simulation();

  // Integrates at most max_steps steps, fewer if the run ends; returns where it is.
  Progress advance(std::uint64_t max_steps);
  bool done() const;
  Progress progress() const;
  RunResults results() const;

  // Raises max_strain (and reopens a finished run so advance continues it, unless it stopped
  // unstable or at the overlap bound).
  void extend(double max_strain);

  // The complete state as a versioned, checksummed blob; restore() continues bit-identically.
  std::vector<std::byte> checkpoint() const;
  // The packing at the end of preparation (empty while still preparing).
  std::vector<std::byte> prepared_packing() const;

  const RunParameters& parameters() const;

 private:
  struct State;
  explicit Simulation(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace granular::engine
