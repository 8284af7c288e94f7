#pragma once
// The contact law a config names, as the engine takes it.
#include "engine/engine_params.hpp"
#include "scenario/config.hpp"

namespace granseg {

inline AnyLaw make_law(const ContactConfig& c) {
  switch (c.law) {
    case ContactLaw::linear: return LinearLaw{c.stiffness};
    case ContactLaw::hertz: return HertzLaw{c.stiffness};
    case ContactLaw::wca: break;
  }
  return WcaLaw{c.epsilon};
}

}  // namespace granseg
