#include "physics/material.h"

#include "core/error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace artimate;
using namespace artimate::physics;

TEST(MaterialTest, defaults_are_the_artisynth_tongue) {
  const Material m;
  EXPECT_EQ(m.model, MaterialModel::mooney_rivlin);
  EXPECT_EQ(m.c10_pa, 1037.0);
  EXPECT_EQ(m.c20_pa, 486.0);
  EXPECT_GT(m.bulk_modulus_pa, 1000 * shear_modulus(m));
  EXPECT_NO_THROW(validate(m));
}

TEST(MaterialTest, rejects_bad_parameters_naming_them) {
  auto expect_names = [](Material m, const char* name) {
    try {
      validate(m);
      ADD_FAILURE() << "no throw for " << name;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  };
  Material m;
  m.c10_pa = 0;
  expect_names(m, "c10_pa");
  m = Material{};
  m.c20_pa = -1;
  expect_names(m, "c20_pa");
  m = Material{};
  m.bulk_modulus_pa = std::numeric_limits<double>::quiet_NaN();
  expect_names(m, "bulk_modulus_pa");
  m = Material{};
  m.model = MaterialModel::neo_hookean;
  m.c20_pa = -1; // ignored by neo-Hookean
  EXPECT_NO_THROW(validate(m));
}

TEST(MaterialTest, model_names_round_trip) {
  for (MaterialModel model : {MaterialModel::mooney_rivlin, MaterialModel::neo_hookean}) {
    EXPECT_EQ(parse_material_model(to_string(model)), model);
  }
  EXPECT_THROW(parse_material_model("ogden"), InputError);
}
