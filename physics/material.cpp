#include "physics/material.h"

#include "core/error.h"

#include <cmath>
#include <sstream>

namespace artimate::physics {

namespace {

void require(bool ok, const std::string& name, double value, const std::string& expected) {
  if (!ok) {
    std::ostringstream s;
    s << "material: " << name << " = " << value << " (expected " << expected << ")";
    throw InputError(s.str());
  }
}

} // namespace

void validate(const Material& m) {
  require(std::isfinite(m.c10_pa) && m.c10_pa > 0, "c10_pa", m.c10_pa, "a finite value > 0");
  if (m.model == MaterialModel::mooney_rivlin) {
    require(std::isfinite(m.c20_pa) && m.c20_pa >= 0, "c20_pa", m.c20_pa, "a finite value >= 0");
  }
  require(std::isfinite(m.bulk_modulus_pa) && m.bulk_modulus_pa > 0, "bulk_modulus_pa",
          m.bulk_modulus_pa, "a finite value > 0");
  if (m.model != MaterialModel::mooney_rivlin && m.model != MaterialModel::neo_hookean) {
    throw InputError("material: unknown model");
  }
}

std::string to_string(MaterialModel model) {
  switch (model) {
  case MaterialModel::mooney_rivlin: return "mooney_rivlin";
  case MaterialModel::neo_hookean: return "neo_hookean";
  }
  return "unknown";
}

MaterialModel parse_material_model(const std::string& text) {
  if (text == "mooney_rivlin") return MaterialModel::mooney_rivlin;
  if (text == "neo_hookean") return MaterialModel::neo_hookean;
  throw InputError("material model '" + text + "': expected mooney_rivlin or neo_hookean");
}

double shear_modulus(const Material& m) { return 2.0 * m.c10_pa; }

} // namespace artimate::physics
