// Error types. Every failure that reaches the user is one of these, with a
// message that says what was wrong and what would be valid.
#pragma once

#include <stdexcept>
#include <string>

#include "panflow/core/failure_kind.hpp"

namespace panflow {

// Base of all panflow errors.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Bad user input: scene files, command-line values, snapshot files.
class InputError : public Error {
 public:
  using Error::Error;
};

// A physics failure detected by the engine (overlap, escape, NaN, event storm,
// time going backwards). The run stops; the message is the diagnosis.
class PhysicsError : public Error {
 public:
  PhysicsError(FailureKind kind, long particle, double time, const std::string& diagnosis)
      : Error(diagnosis), kind_(kind), particle_(particle), time_(time) {}
  FailureKind kind() const { return kind_; }
  long particle() const { return particle_; }  // -1 if not tied to one particle
  double time() const { return time_; }

 private:
  FailureKind kind_;
  long particle_;
  double time_;
};

}  // namespace panflow
