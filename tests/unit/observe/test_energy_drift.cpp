// observe/energy_drift.hpp: the online least-squares drift against the closed-form line fit.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include <mrfluid/observe/energy_drift.hpp>

TEST_CASE("energy_drift: exact on a line, zero on a constant, equal to the two-pass fit on noisy data") {
  mrfluid::energy_drift line, flat;
  for (int k = 0; k <= 1000; ++k) {
    const double t = 1e-3 * k;
    line.add(t, 3.0 + 2.0 * t);
    flat.add(t, 7.5);
  }
  CHECK(line.samples() == 1001);
  CHECK(line.slope() == doctest::Approx(2.0).epsilon(1e-12));
  CHECK(line.relative() == doctest::Approx(2.0 * 1.0 / 3.0).epsilon(1e-12));
  CHECK(flat.relative() == 0.0);

  // a large constant with a small trend and an oscillation: the regime of an energy record
  std::vector<double> t, e;
  mrfluid::energy_drift d;
  for (int k = 0; k < 10000; ++k) {
    t.push_back(5.0 + 2e-7 * k);
    e.push_back(1e3 * (1 + 1e-9 * k + 1e-6 * std::sin(0.37 * k)));
    d.add(t.back(), e.back());
  }
  double tm = 0, em = 0;
  for (std::size_t k = 0; k < t.size(); ++k) tm += t[k] / 1e4, em += e[k] / 1e4;
  double num = 0, den = 0;
  for (std::size_t k = 0; k < t.size(); ++k)
    num += (t[k] - tm) * (e[k] - em), den += (t[k] - tm) * (t[k] - tm);
  const double reference = std::abs(num / den * (t.back() - t.front()) / e.front());
  CHECK(reference == doctest::Approx(1e-5).epsilon(0.05));  // the trend: 1e-9 per sample x 1e4
  CHECK(d.relative() == doctest::Approx(reference).epsilon(1e-6));
}
