// Sheared channel: Couette flow between a fixed bottom wall and a top plate moving at U, the shear
// cell of the seed's rheology study (Section 6.2) without particles. Prints the wall shear stress
// measured by momentum exchange against the analytic sigma = rho nu U / H = eta gamma_dot, and
// writes the density and velocity fields in SI units as VTK image data (ParaView) into `out`.
//
//   sheared_channel --scene examples/sheared_channel/sheared_channel.json --out output
//       ->  output/sheared_channel.vti, output/scene.json
//
// Fluid as in the seed (Section 6): rho = 1000 kg/m^3, eta = 0.1 Pa s (nu = 1e-4 m^2/s), lattice
// spacing h = 0.5 um, tau = 0.75 (dt = 2.08e-10 s), shear rate 750 1/s; the channel is 32 x 16 um.
// These are the defaults and the scene file's values; --help lists the keys.
#include <array>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <mrfluid/core/units.hpp>
#include <mrfluid/io/vtk.hpp>
#include <mrfluid/lattice/D2Q9.hpp>
#include <mrfluid/lbm/fluid.hpp>
#include <mrfluid/plan/scene_command_line.hpp>
#include <string>

int main(int argc, char** argv) {
  try {
    mrfluid::scene_command_line cli(
        "sheared_channel",
        "Couette flow of the seed's fluid between a fixed and a moving plate: the "
        "momentum-exchange wall stress against eta gamma_dot.",
        MRFLUID_DEFAULT_SCENE);
    cli.key("shear_rate", "gamma_dot = U / H [1/s]", "750")
        .key("viscosity", "eta [Pa s]", "0.1")
        .key("fluid_density", "rho [kg/m^3]", "1000")
        .key("lattice_spacing", "h [m]", "0.5e-6")
        .key("tau", "BGK relaxation time", "0.75")
        .key("nodes_x", "nodes along the flow (periodic)", "64")
        .key("nodes_y", "nodes across the channel: H = nodes_y h", "32")
        .key("out", "output folder", "output");
    const auto parsed = cli.parse(argc, argv);
    if (!parsed) return cli.exit_code();
    auto s = *parsed;
    const double shear_rate = mrfluid::take_number(s, "shear_rate", 750.0);
    const double eta = mrfluid::take_number(s, "viscosity", 0.1);
    const double rho = mrfluid::take_number(s, "fluid_density", 1000.0);
    const double h = mrfluid::take_number(s, "lattice_spacing", 0.5e-6);
    const double tau = mrfluid::take_number(s, "tau", 0.75);
    const std::size_t nx = mrfluid::take_number<std::size_t>(s, "nodes_x", 64);
    const std::size_t ny = mrfluid::take_number<std::size_t>(s, "nodes_y", 32);
    const std::filesystem::path out = mrfluid::take_word(s, "out", "output");
    mrfluid::require_all_used(s);
    std::filesystem::create_directories(out);
    mrfluid::write_scene_file(out / "scene.json", *parsed);  // rerun: --scene out/scene.json
    const double nu = eta / rho;
    const mrfluid::unit_converter units(h, tau, nu, rho);
    const double height = double(ny) * h;
    const double u_top = units.velocity_to_lattice(shear_rate * height);

    using fluid_t = mrfluid::lattice_fluid<mrfluid::D2Q9, mrfluid::bgk, double, mrfluid::aa_pattern>;
    fluid_t::params p;
    p.extent = {nx, ny};
    p.tau = tau;
    p.boundary[1].walls = true;
    p.boundary[1].upper_velocity = {u_top, 0.0};
    fluid_t fluid(p);

    // Run to steady state: the top-wall force changes by less than 1e-9 relative over 500 steps.
    double previous = 0, force = 0;
    for (std::size_t chunk = 0; chunk < 400; ++chunk) {
      fluid.run(500);
      force = -fluid.wall_force(1, 1)[0] / double(nx);  // lattice force per unit length = stress
      if (chunk > 0 && std::abs(force - previous) < 1e-9 * std::abs(force)) break;
      previous = force;
    }

    const double sigma_lattice = double(p.rho0) * fluid.viscosity() * u_top / double(ny);
    const double sigma = units.stress_to_physical(force);
    const double sigma_exact = units.dynamic_viscosity() * shear_rate;
    const auto m = fluid.macroscopic();
    double profile_error = 0;
    for (std::size_t j = 0; j < ny; ++j)
      profile_error = std::max(profile_error,
                               std::abs(m.u[0][m.index(nx / 2, j)] - u_top * (double(j) + 0.5) / double(ny)));

    std::printf("sheared channel (D2Q9, BGK, %s): %zu x %zu nodes, tau = %.3f, dt = %.4g s\n",
                fluid_t::streaming::name, nx, ny, tau, units.time_step());
    std::printf("  top plate speed      %.6g m/s (lattice %.4g), shear rate %.1f 1/s\n", shear_rate * height,
                u_top, shear_rate);
    std::printf("  steps                %zu (%.4g s physical)\n", fluid.steps_done(),
                units.time_to_physical(double(fluid.steps_done())));
    std::printf("  wall shear stress    %.8g Pa (momentum exchange on the top plate)\n", sigma);
    std::printf("  analytic rho nu U/H  %.8g Pa (lattice: measured %.6e, analytic %.6e)\n", sigma_exact,
                force, sigma_lattice);
    std::printf("  relative error       %.3e\n", std::abs(sigma - sigma_exact) / sigma_exact);
    std::printf("  velocity profile     max deviation from linear %.3e of U\n", profile_error / u_top);

    const std::filesystem::path file = out / "sheared_channel.vti";
    auto img = mrfluid::vtk_image::lattice({nx, ny, 1}, h);  // node (i, j) at ((i + 1/2) h, (j + 1/2) h)
    // SI units, as ParaView users expect
    img.add_scalar(
           "density_kg_per_m3",
           [&](std::size_t i, std::size_t j) { return units.density_to_physical(m.rho[m.index(i, j)]); })
        .add_vector("velocity_m_per_s", [&](std::size_t i, std::size_t j) {
          return std::array{units.velocity_to_physical(m.u[0][m.index(i, j)]),
                            units.velocity_to_physical(m.u[1][m.index(i, j)])};
        });
    img.write(file.string());
    std::printf("  wrote %s\n", file.string().c_str());
    return std::abs(sigma - sigma_exact) / sigma_exact < 0.01 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sheared_channel: %s\n", e.what());
    return 2;
  }
}
