// What the model needs from a time integration scheme.
#pragma once

#include "reference/spectral/model_state.hpp"

namespace sphsw::spectral {

class TimeStepper {
public:
  virtual ~TimeStepper() = default;
  virtual void start(const ModelState& initial) = 0; // sets time 0
  virtual void step() = 0;                            // advances by dt
  virtual const ModelState& current() const = 0;
  virtual long steps_taken() const = 0;
};

} // namespace sphsw::spectral
