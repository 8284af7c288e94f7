#include "scenario/contact_law.hpp"

#include "scenario/config.hpp"

namespace granseg {

const std::vector<std::pair<std::string, ContactLaw>> kLawNames{
    {"wca", ContactLaw::wca}, {"linear", ContactLaw::linear}, {"hertz", ContactLaw::hertz}};

AnyLaw make_law(const ContactConfig& c) {
  switch (c.law) {
    case ContactLaw::linear: return LinearLaw{c.stiffness};
    case ContactLaw::hertz: return HertzLaw{c.stiffness};
    case ContactLaw::wca: break;
  }
  return WcaLaw{c.epsilon};
}

}  // namespace granseg
