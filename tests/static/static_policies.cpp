// Every policy against its concept, over one type list per slot of the coupled stepper: the one
// place that says which types model which concept (the headers no longer assert it themselves).
// A type that stops modelling its concept fails here, named in the diagnostic.
#include <doctest/doctest.h>

#include <mrfluid/mrfluid.hpp>

namespace {
using namespace mrfluid;

template <class... Ts>
struct list {};

// ---- one checker per concept: static_assert per type, so the failing type is named ----------
template <class L>
consteval bool contact_law() {
  static_assert(ContactLaw<L>, "not a ContactLaw");
  return true;
}
template <class... Ls>
consteval bool contact_laws(list<Ls...>) {
  return (contact_law<Ls>() && ...);
}

template <class I, class P>
consteval bool integrator() {
  static_assert(Integrator<I, P>, "not an Integrator for this particle set");
  return true;
}
template <class P, class... Is>
consteval bool integrators(list<Is...>) {
  return (integrator<Is, P>() && ...);
}

template <class M>
consteval bool magnetic_model() {
  static_assert(MagneticModel<M>, "not a MagneticModel");
  return true;
}
template <class... Ms>
consteval bool magnetic_models(list<Ms...>) {
  return (magnetic_model<Ms>() && ...);
}

template <class H, class P>
consteval bool hydrodynamics() {
  static_assert(Hydrodynamics<H, P>, "not a Hydrodynamics policy for this particle set");
  return true;
}
template <class P, class... Hs>
consteval bool hydrodynamics_list(list<Hs...>) {
  return (hydrodynamics<Hs, P>() && ...);
}

template <class H>
consteval bool linear_drag() {
  static_assert(LinearDrag<H>, "not a LinearDrag");
  return true;
}
template <class... Hs>
consteval bool linear_drags(list<Hs...>) {
  return (linear_drag<Hs>() && ...);
}

template <class C, class L, class Real>
consteval bool collision_model() {
  static_assert(CollisionModel<C, L, Real>, "not a CollisionModel on this lattice");
  return true;
}
template <class L, class Real, class... Cs>
consteval bool collision_models(list<Cs...>) {
  return (collision_model<Cs, L, Real>() && ...);
}

template <class L>
consteval bool lattice() {
  static_assert(Lattice<L>, "not a Lattice");
  return true;
}
template <class... Ls>
consteval bool lattices(list<Ls...>) {
  return (lattice<Ls>() && ...);
}

template <class S>
consteval bool streaming_scheme() {
  static_assert(StreamingScheme<S>, "not a StreamingScheme");
  return true;
}
template <class... Ss>
consteval bool streaming_schemes(list<Ss...>) {
  return (streaming_scheme<Ss>() && ...);
}

// ---- the lists -----------------------------------------------------------------------------
using contact_law_list =
    list<hertz<double>, hertz<float>, linear_spring_dashpot<double>, linear_spring_dashpot<float>>;
static_assert(contact_laws(contact_law_list{}));

using integrator_list = list<central_difference, velocity_verlet, overdamped<>>;
static_assert(integrators<particle_set<2, double>>(integrator_list{}));
static_assert(integrators<particle_set<3, double>>(integrator_list{}));
static_assert(integrators<particle_set<3, float>>(list<central_difference, velocity_verlet>{}));

using magnetic_model_list =
    list<fixed_dipole<2>, fixed_dipole<3>, mutual_dipole<2>, mutual_dipole<3, double, jacobi>,
         mutual_dipole<3, double, conjugate_gradient>, mutual_dipole<2, float, conjugate_gradient>,
         cutoff_tabulated<3>, cutoff_tabulated<2>, cutoff_tabulated<3, double, mutual_moments<>>,
         cutoff_tabulated<2, float>>;
static_assert(magnetic_models(magnetic_model_list{}));

using hydrodynamics_list_t = list<stokes_drag<double>>;
static_assert(hydrodynamics_list<particle_set<2, double>>(hydrodynamics_list_t{}));
static_assert(hydrodynamics_list<particle_set<3, double>>(hydrodynamics_list_t{}));
static_assert(linear_drags(list<stokes_drag<double>, stokes_drag<float>>{}));

using collision_list = list<bgk, psm<>>;
static_assert(collision_models<D2Q9, double>(collision_list{}));
static_assert(
    collision_models<D3Q19, double>(list<bgk, psm<psm_weighting::solid_fraction, psm_solid::holdych, 3>>{}));
static_assert(collision_models<D3Q19, float>(list<bgk>{}));

static_assert(lattices(list<D2Q9, D3Q19>{}));
static_assert(streaming_schemes(list<two_lattice, aa_pattern>{}));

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
