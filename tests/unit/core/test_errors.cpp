#include <doctest/doctest.h>

#include <mrfluid/core/errors.hpp>
#include <string>

TEST_CASE("invalid_parameter names the parameter, its value and the requirement") {
  try {
    mrfluid::require(0.4 > 0.5, "tau", 0.4, "must be > 0.5");
    FAIL("require did not throw");
  } catch (const mrfluid::invalid_parameter& e) {
    const std::string what = e.what();
    CHECK(e.parameter() == "tau");
    CHECK(what.find("tau") != std::string::npos);
    CHECK(what.find("0.4") != std::string::npos);
    CHECK(what.find("must be > 0.5") != std::string::npos);
  }
  CHECK_NOTHROW(mrfluid::require(true, "tau", 0.6, "must be > 0.5"));
}
