// Every policy against its concept, over one type list per slot of the coupled stepper: the one
// place that says which types model which concept (the headers no longer assert it themselves).
// A type that stops modelling its concept fails here, named in the diagnostic.
#include <doctest/doctest.h>

#include <mrfluid/mrfluid.hpp>

namespace {
using namespace mrfluid;

template <class... Ts>
struct list {};

/// Calls check.operator()<T>() for every T of the list; each check static_asserts its concept on
/// T, so a failure names the type ("required from here" with T spelled out).
template <class... Ts, class Check>
consteval bool each(list<Ts...>, Check check) {
  return (check.template operator()<Ts>() && ...);
}

// ---- the lists -----------------------------------------------------------------------------
using contact_laws =
    list<hertz<double>, hertz<float>, linear_spring_dashpot<double>, linear_spring_dashpot<float>>;
static_assert(each(contact_laws{}, []<class T>() {
  static_assert(ContactLaw<T>, "not a ContactLaw");
  return true;
}));

template <class P>
constexpr auto integrator_on = []<class T>() {
  static_assert(Integrator<T, P>, "not an Integrator for this particle set");
  return true;
};
using integrators = list<central_difference, velocity_verlet, overdamped<>>;
static_assert(each(integrators{}, integrator_on<particle_set<2, double>>));
static_assert(each(integrators{}, integrator_on<particle_set<3, double>>));
static_assert(each(list<central_difference, velocity_verlet>{}, integrator_on<particle_set<3, float>>));

using magnetic_models =
    list<fixed_dipole<2>, fixed_dipole<3>, mutual_dipole<2>, mutual_dipole<3, double, jacobi>,
         mutual_dipole<3, double, conjugate_gradient>, mutual_dipole<2, float, conjugate_gradient>,
         cutoff_tabulated<3>, cutoff_tabulated<2>, cutoff_tabulated<3, double, mutual_moments<>>,
         cutoff_tabulated<2, float>>;
static_assert(each(magnetic_models{}, []<class T>() {
  static_assert(MagneticModel<T>, "not a MagneticModel");
  return true;
}));

template <class P>
constexpr auto hydrodynamics_on = []<class T>() {
  static_assert(Hydrodynamics<T, P>, "not a Hydrodynamics policy for this particle set");
  return true;
};
using drags = list<stokes_drag<double>>;
static_assert(each(drags{}, hydrodynamics_on<particle_set<2, double>>));
static_assert(each(drags{}, hydrodynamics_on<particle_set<3, double>>));
static_assert(each(list<stokes_drag<double>, stokes_drag<float>>{}, []<class T>() {
  static_assert(LinearDrag<T>, "not a LinearDrag");
  return true;
}));

template <class L, class Real>
constexpr auto collision_on = []<class T>() {
  static_assert(CollisionModel<T, L, Real>, "not a CollisionModel on this lattice");
  return true;
};
static_assert(each(list<bgk, trt, psm<>, psm<trt>>{}, collision_on<D2Q9, double>));
static_assert(each(list<bgk, trt, psm<trt, psm_weighting::solid_fraction, psm_solid::holdych>>{},
                   collision_on<D3Q19, double>));
static_assert(each(list<bgk, trt>{}, collision_on<D3Q19, float>));

static_assert(each(list<D2Q9, D3Q19>{}, []<class T>() {
  static_assert(Lattice<T>, "not a Lattice");
  return true;
}));
static_assert(each(list<two_lattice, aa_pattern>{}, []<class T>() {
  static_assert(StreamingScheme<T>, "not a StreamingScheme");
  return true;
}));

// ---- and what must not pass ----------------------------------------------------------------
static_assert(!ContactLaw<int>);
static_assert(!Integrator<int, particle_set<2, double>>);
static_assert(!MagneticModel<int>);
static_assert(!Hydrodynamics<int, particle_set<2, double>>);
static_assert(!CollisionModel<int, D2Q9, double>);
static_assert(!Lattice<int>);
static_assert(!StreamingScheme<int>);
}  // namespace

TEST_CASE("static_policies: every policy models its concept (compile-time; this case only runs)") {
  CHECK(true);
}
