// Initial states: a loose random bed placed without overlap in the resting pan.
#pragma once

#include <cstdint>

#include "panflow/sim/params.hpp"

namespace panflow::sim {

// Deterministic, portable random numbers (the same on every platform for a
// seed, unlike std:: distributions): SplitMix64.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  double normal();  // standard normal (Box-Muller)

 private:
  std::uint64_t state_;
};

// N particles on a jittered cubic lattice inside the pan at its pose of drive
// time 0 (model.md M1), the lattice spacing chosen for volume fraction
// `fill_fraction`, filled from the bottom up in random order of sites; small
// random velocities (0.1 sqrt(g sigma)), no spin. Throws InputError if N does
// not fit below the lid.
ParticleState makeRandomBed(const SimConfig& config, double fill_fraction, std::uint64_t seed);

}  // namespace panflow::sim
