// Material::validate against the constraints of ets-model.md §1.
#include <catch2/catch.hpp>

#include <limits>

#include "ets/error.h"
#include "ets/model/material.h"

namespace {

// Valid H and κ; α, β, φ0 and densification at their defaults.
ets::Material valid_material() {
  ets::Material m;
  m.hardness = 1e8;
  m.bulk_modulus = 1e10;
  return m;
}

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

}  // namespace

TEST_CASE("material: defaults with valid H and kappa are accepted", "[model][material]") {
  const ets::Material m = valid_material();
  CHECK(m.alpha == 5.0);
  CHECK(m.beta == 3.0);
  CHECK(m.porosity == 0.0);
  CHECK_FALSE(m.densification);
  CHECK_NOTHROW(m.validate());
  ets::Material porous = m;
  porous.porosity = 0.4;
  porous.densification = true;
  CHECK_NOTHROW(porous.validate("case.toml"));
}

TEST_CASE("material: hardness has no default", "[model][material]") {
  const ets::Material m;
  REQUIRE_THROWS_AS(m.validate(), ets::InputError);
  REQUIRE_THROWS_WITH(m.validate(), Catch::Contains("material.hardness"));
}

TEST_CASE("material: each violated constraint is named", "[model][material]") {
  SECTION("hardness") {
    for (double H : {0.0, -1.0, kNaN, kInf}) {
      ets::Material m = valid_material();
      m.hardness = H;
      REQUIRE_THROWS_AS(m.validate(), ets::InputError);
      REQUIRE_THROWS_WITH(m.validate(), Catch::Contains("material.hardness") &&
                                            Catch::Contains("must be finite and > 0"));
    }
  }
  SECTION("bulk_modulus must exceed beta*hardness") {
    for (double kappa : {3e8, 1e8, 0.0, kNaN, kInf}) {
      ets::Material m = valid_material();
      m.bulk_modulus = kappa;
      REQUIRE_THROWS_AS(m.validate(), ets::InputError);
      REQUIRE_THROWS_WITH(m.validate(), Catch::Contains("material.bulk_modulus") &&
                                            Catch::Contains("beta*hardness = 3e+08"));
    }
    ets::Material m = valid_material();
    m.bulk_modulus = 3.0000001e8;  // just above β·H
    CHECK_NOTHROW(m.validate());
  }
  SECTION("alpha") {
    for (double a : {1.0, 0.5, kNaN, kInf}) {
      ets::Material m = valid_material();
      m.alpha = a;
      REQUIRE_THROWS_WITH(m.validate(), Catch::Contains("material.alpha") &&
                                            Catch::Contains("> 1"));
    }
  }
  SECTION("beta") {
    for (double b : {1.0, -2.0, kNaN, kInf}) {
      ets::Material m = valid_material();
      m.beta = b;
      REQUIRE_THROWS_WITH(m.validate(), Catch::Contains("material.beta") &&
                                            Catch::Contains("> 1"));
    }
  }
  SECTION("porosity") {
    for (double phi : {-0.1, 1.0, 1.5, kNaN}) {
      ets::Material m = valid_material();
      m.porosity = phi;
      REQUIRE_THROWS_WITH(m.validate(), Catch::Contains("material.porosity") &&
                                            Catch::Contains("0 <= porosity < 1"));
    }
  }
}

TEST_CASE("material: the message names source, key and value", "[model][material]") {
  ets::Material m = valid_material();
  m.alpha = 0.75;
  try {
    m.validate("cases/die.toml");
    FAIL("validate() accepted alpha = 0.75");
  } catch (const ets::InputError& e) {
    CHECK(e.file() == "cases/die.toml");
    CHECK(e.key() == "material.alpha");
    CHECK_THAT(e.what(), Catch::Contains("cases/die.toml") && Catch::Contains("= 0.75"));
  }
}

TEST_CASE("material: solid volumes of section 1", "[model][material]") {
  ets::Material m = valid_material();
  m.porosity = 0.25;
  // Exact in binary floating point: (1 − 0.25)·2 = 1.5.
  CHECK(m.true_solid_volume(2.0) == 1.5);
  CHECK(m.pressure_law_solid_volume(2.0) == 2.0);  // [choice] non-porous without densification
  m.densification = true;
  CHECK(m.pressure_law_solid_volume(2.0) == 1.5);
}
