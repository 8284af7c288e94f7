#pragma once
// The contact laws a config can name (contact.law), and the law each name builds for the
// engine. A new law: its struct in model/normal_laws.hpp (and in AnyLaw), its value here,
// its name and construction in contact_law.cpp.
#include <string>
#include <utility>
#include <vector>

#include "model/normal_laws.hpp"

namespace granseg {

enum class ContactLaw { wca, linear, hertz };

// Each law's name in the config.
extern const std::vector<std::pair<std::string, ContactLaw>> kLawNames;

struct ContactConfig;
// The law with the config's parameters (epsilon for WCA, stiffness for the springs).
AnyLaw make_law(const ContactConfig& c);

}  // namespace granseg
