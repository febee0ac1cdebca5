#include <doctest/doctest.h>

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <mrfluid/core/particles.hpp>
#include <mrfluid/coupling/solid_fraction.hpp>
#include <mrfluid/io/vtk.hpp>
#include <string>
#include <vector>

#include "vtk_reader.hpp"

namespace fs = std::filesystem;

namespace {
fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "mrfluid_unit_io_vtk";
  fs::create_directories(dir);
  return dir / name;
}

const mrfluid::vtk_encoding encodings[] = {mrfluid::vtk_encoding::ascii, mrfluid::vtk_encoding::binary};
const char* label(mrfluid::vtk_encoding e) { return e == mrfluid::vtk_encoding::ascii ? "ascii" : "binary"; }

// A particle container with the members write_vtk_particles reads (the shape of mrfluid::particle_set<2>).
struct particles_2d {
  std::vector<Eigen::Vector2d> position, velocity, force, moment;
  std::vector<double> omega, torque, radius, mass;
};
}  // namespace

TEST_CASE("2D image: extents, origin, spacing, names and values (ascii and binary)") {
  const std::size_t nx = 4, ny = 3;
  std::vector<double> rho(nx * ny);
  std::vector<float> ux(nx * ny), uy(nx * ny);
  for (std::size_t j = 0; j < ny; ++j)
    for (std::size_t i = 0; i < nx; ++i) {
      const std::size_t n = i + nx * j;
      rho[n] = 1.0 + 0.1 * static_cast<double>(n) + 1e-13;
      ux[n] = 0.5f * static_cast<float>(i);
      uy[n] = -0.25f * static_cast<float>(j);
    }
  for (const auto enc : encodings) {
    CAPTURE(label(enc));
    const fs::path path = scratch(std::string("grid2d_") + label(enc) + ".vti");
    mrfluid::vtk_image img({nx, ny, 1}, {0.5, -1.0, 0.0}, {0.25, 0.25, 0.25});
    img.add_scalar("density", rho)
        .add_vector("velocity", ux, uy)
        .add_scalar("flag",
                    [](std::size_t i, std::size_t j) { return static_cast<std::int32_t>(10 * j + i); })
        .add_vector("xy", [](std::size_t i, std::size_t j) { return Eigen::Vector2d(double(i), double(j)); });
    img.write(path, enc);
    CHECK_FALSE(fs::exists(path.string() + ".tmp"));

    const auto f = vtk_test::parse(path.string());
    CHECK(f.find("VTKFile").attributes.at("type") == "ImageData");
    CHECK(f.find("VTKFile").attributes.at("header_type") == "UInt64");
    const auto& image = f.find("ImageData");
    CHECK(image.attributes.at("WholeExtent") == "0 3 0 2 0 0");
    CHECK(image.attributes.at("Origin") == "0.5 -1 0");
    CHECK(image.attributes.at("Spacing") == "0.25 0.25 0.25");
    CHECK(f.find("Piece").attributes.at("Extent") == "0 3 0 2 0 0");
    REQUIRE(f.arrays.size() == 4);
    for (const auto& a : f.arrays) CHECK(a.parent == "PointData");

    const auto& d = f.get("density");
    CHECK(d.type == "Float64");
    CHECK(d.components == 1);
    REQUIRE(d.values.size() == nx * ny);
    for (std::size_t n = 0; n < nx * ny; ++n) CHECK(d.values[n] == rho[n]);  // exact in both encodings

    const auto& u = f.get("velocity");
    CHECK(u.type == "Float32");
    CHECK(u.components == 3);
    REQUIRE(u.values.size() == 3 * nx * ny);
    for (std::size_t n = 0; n < nx * ny; ++n) {
      CHECK(u.values[3 * n] == double(ux[n]));
      CHECK(u.values[3 * n + 1] == double(uy[n]));
      CHECK(u.values[3 * n + 2] == 0.0);
    }
    const auto& flag = f.get("flag");
    CHECK(flag.type == "Int32");
    CHECK(flag.values[2 + nx * 1] == 12.0);
    const auto& xy = f.get("xy");
    CHECK(xy.values[3 * (3 + nx * 2)] == 3.0);
    CHECK(xy.values[3 * (3 + nx * 2) + 1] == 2.0);
    CHECK(xy.values[3 * (3 + nx * 2) + 2] == 0.0);
  }
}

// The lattice's convention (coupling/solid_fraction.hpp, docs/units.md): node i is the centre
// (i + 1/2) h of its cell, so n nodes span n h (475 nodes: 237.5 um at h = 0.5 um).
// vtk_image::lattice must put each node where the PSM coverage puts it: a particle at X (lattice
// units) sees the node of its cell at X + offset. Exact comparisons: every value is a dyadic
// fraction (h = 0.5, X = 2.25, 1.75), so no rounding enters.
TEST_CASE("lattice image: node i at (i + 1/2) h, as the PSM coverage has it (2D and 3D)") {
  const double h = 0.5;
  const auto img = mrfluid::vtk_image::lattice({475, 201, 1}, h);
  CHECK(img.origin() == std::array<double, 3>{0.25, 0.25, 0.0});  // 2D: the plane z = 0
  CHECK(img.spacing() == std::array<double, 3>{h, h, h});
  const auto img3 = mrfluid::vtk_image::lattice({4, 4, 4}, h);
  CHECK(img3.origin() == std::array<double, 3>{0.25, 0.25, 0.25});
  // the span of the cells: n nodes at (i + 1/2) h fill [0, n h), 475 x 201 -> 237.5 x 100.5
  CHECK(img.origin()[0] - h / 2 + 475 * h == 237.5);
  CHECK(img.origin()[1] - h / 2 + 201 * h == 100.5);
  const mrfluid::lattice_extent<2> lat{{475, 201}, {true, false}};
  const Eigen::Vector2d X(2.25, 1.75);
  int seen = 0;
  mrfluid::for_each_covered_cell(lat, X, 0.25,
                                 [&](const std::array<int, 2>& node, const Eigen::Vector2d& offset, double) {
                                   ++seen;
                                   CHECK(img.origin()[0] + node[0] * h == (X.x() + offset.x()) * h);
                                   CHECK(img.origin()[1] + node[1] * h == (X.y() + offset.y()) * h);
                                 });
  CHECK(seen > 0);
  // the file carries that origin
  const fs::path path = scratch("lattice.vti");
  auto small = mrfluid::vtk_image::lattice({2, 2, 1}, h);
  small.add_scalar("rho", std::vector<double>(4, 1.0)).write(path);
  CHECK(vtk_test::parse(path.string()).find("ImageData").attributes.at("Origin") == "0.25 0.25 0");
}

TEST_CASE("3D image: x varies fastest, callables of (i, j, k), 3-component vectors") {
  const std::size_t nx = 3, ny = 2, nz = 5;
  std::vector<Eigen::Vector3f> v(nx * ny * nz);
  for (std::size_t n = 0; n < v.size(); ++n) v[n] = Eigen::Vector3f(float(n), float(2 * n), float(3 * n));
  for (const auto enc : encodings) {
    CAPTURE(label(enc));
    const fs::path path = scratch(std::string("grid3d_") + label(enc) + ".vti");
    mrfluid::vtk_image img({nx, ny, nz}, {0, 0, 0}, {1, 2, 3});
    img.add_scalar(
        "index", [&](std::size_t i, std::size_t j, std::size_t k) { return double(i + nx * (j + ny * k)); });
    img.add_vector("ijk", [](std::size_t i, std::size_t j, std::size_t k) {
      return std::array<std::int64_t, 3>{std::int64_t(i), std::int64_t(j), std::int64_t(k)};
    });
    img.add_vector("v", v);
    img.write(path, enc);
    const auto f = vtk_test::parse(path.string());
    CHECK(f.find("ImageData").attributes.at("WholeExtent") == "0 2 0 1 0 4");
    CHECK(f.find("ImageData").attributes.at("Spacing") == "1 2 3");
    const auto& index = f.get("index");
    for (std::size_t n = 0; n < nx * ny * nz; ++n) CHECK(index.values[n] == double(n));
    const auto& ijk = f.get("ijk");
    CHECK(ijk.type == "Int64");
    const std::size_t n = 2 + nx * (1 + ny * 4);
    CHECK(ijk.values[3 * n] == 2.0);
    CHECK(ijk.values[3 * n + 1] == 1.0);
    CHECK(ijk.values[3 * n + 2] == 4.0);
    const auto& vv = f.get("v");
    CHECK(vv.type == "Float32");
    CHECK(vv.values[3 * 7 + 2] == 21.0);
  }
}

TEST_CASE("particles: PolyData points with radius, velocity, moment, force (2D padded with z = 0)") {
  particles_2d p;
  for (int k = 0; k < 5; ++k) {
    p.position.emplace_back(1.0 * k, 2.0 * k);
    p.velocity.emplace_back(-1.0 * k, 0.5);
    p.force.emplace_back(3.0, 1e-20 * k);
    p.moment.emplace_back(0.0, 4e-12 * (k + 1));
    p.omega.push_back(0.1 * k);
    p.torque.push_back(-0.2 * k);
    p.radius.push_back(1.5e-6 + 1e-7 * k);
    p.mass.push_back(1e-15);
  }
  for (const auto enc : encodings) {
    CAPTURE(label(enc));
    const fs::path path = scratch(std::string("particles_") + label(enc) + ".vtp");
    mrfluid::write_vtk_particles(path, p, enc);
    const auto f = vtk_test::parse(path.string());
    CHECK(f.find("VTKFile").attributes.at("type") == "PolyData");
    CHECK(f.find("Piece").attributes.at("NumberOfPoints") == "5");
    CHECK(f.find("Piece").attributes.at("NumberOfVerts") == "5");
    const auto& pts = f.get("Points");
    CHECK(pts.parent == "Points");
    CHECK(pts.components == 3);
    REQUIRE(pts.values.size() == 15);
    CHECK(pts.values[3 * 4 + 0] == 4.0);
    CHECK(pts.values[3 * 4 + 1] == 8.0);
    CHECK(pts.values[3 * 4 + 2] == 0.0);
    CHECK(f.get("radius").values[3] == p.radius[3]);
    CHECK(f.get("velocity").values[3 * 2] == -2.0);
    CHECK(f.get("force").values[3 * 4 + 1] == p.force[4].y());
    CHECK(f.get("moment").values[3 * 1 + 1] == p.moment[1].y());
    CHECK(f.get("omega").values[3 * 3 + 2] == p.omega[3]);
    CHECK(f.get("torque").values[3 * 3 + 0] == 0.0);
    CHECK(f.get("mass").values[0] == 1e-15);
    const auto& conn = f.get("connectivity");
    const auto& off = f.get("offsets");
    CHECK(conn.parent == "Verts");
    for (std::size_t k = 0; k < 5; ++k) {
      CHECK(conn.values[k] == double(k));
      CHECK(off.values[k] == double(k + 1));
    }
  }
}

TEST_CASE("vtk_points from a callable, 3D, with extra fields") {
  const fs::path path = scratch("points3d.vtp");
  mrfluid::vtk_points pts(3, [](std::size_t p) { return Eigen::Vector3d(double(p), 0.0, -double(p)); });
  pts.add_scalar("id", [](std::size_t p) { return static_cast<std::uint8_t>(p + 200); });
  pts.write(path);
  const auto f = vtk_test::parse(path.string());
  CHECK(f.get("Points").values[3 * 2 + 2] == -2.0);
  CHECK(f.get("id").type == "UInt8");
  CHECK(f.get("id").values[2] == 202.0);
}

TEST_CASE("empty particle set writes a valid file") {
  const fs::path path = scratch("empty.vtp");
  particles_2d p;
  mrfluid::write_vtk_particles(path, p, mrfluid::vtk_encoding::binary);
  const auto f = vtk_test::parse(path.string());
  CHECK(f.find("Piece").attributes.at("NumberOfPoints") == "0");
  CHECK(f.get("Points").values.empty());
}

TEST_CASE("series (.pvd) lists each snapshot with its time") {
  const fs::path path = scratch("series.pvd");
  mrfluid::write_vtk_series(path, {{0.0, "fluid_0.vti"}, {2.5e-9, "fluid_1.vti"}});
  const auto f = vtk_test::parse(path.string());
  REQUIRE(f.count("DataSet") == 2);
  CHECK(f.elements.back().attributes.at("file") == "fluid_1.vti");
  CHECK(std::stod(f.elements.back().attributes.at("timestep")) == 2.5e-9);
}

TEST_CASE("bad input is rejected, naming the field and value") {
  mrfluid::vtk_image img({4, 3, 1});
  std::vector<double> wrong(5);
  try {
    img.add_scalar("density", wrong);
    FAIL("accepted a field of the wrong size");
  } catch (const mrfluid::invalid_parameter& e) {
    const std::string what = e.what();
    CHECK(what.find("density") != std::string::npos);
    CHECK(what.find("= 5") != std::string::npos);
    CHECK(what.find("12") != std::string::npos);
  }
  std::vector<double> ok(12);
  img.add_scalar("density", ok);
  CHECK_THROWS_WITH_AS(img.add_scalar("density", ok), doctest::Contains("already used"),
                       mrfluid::invalid_parameter);
  CHECK_THROWS_WITH_AS(img.add_scalar("a<b", ok), doctest::Contains("a<b"), mrfluid::invalid_parameter);
  CHECK_THROWS_WITH_AS(img.add_scalar("", ok), doctest::Contains("empty"), mrfluid::invalid_parameter);
  CHECK_THROWS_WITH_AS(mrfluid::vtk_image({0, 3, 1}), doctest::Contains("points[0]"),
                       mrfluid::invalid_parameter);
  CHECK_THROWS_WITH_AS(mrfluid::vtk_image({2, 3, 1}, {0, 0, 0}, {1, -1, 1}),
                       doctest::Contains("spacing[1] = -1"), mrfluid::invalid_parameter);
  mrfluid::vtk_image grid3d({2, 2, 2});
  CHECK_THROWS_WITH_AS(grid3d.add_scalar("f", [](std::size_t i, std::size_t j) { return double(i + j); }),
                       doctest::Contains("points[2]"), mrfluid::invalid_parameter);
}

TEST_CASE("a failed write throws io_error naming the path and leaves the old file intact") {
  const fs::path path = scratch("kept.vti");
  mrfluid::vtk_image img({2, 2, 1});
  img.add_scalar("a", std::vector<double>{1, 2, 3, 4});
  img.write(path, mrfluid::vtk_encoding::ascii);
  const std::string before = vtk_test::read_all(path.string());

  const fs::path missing = scratch("no_such_dir") / "x.vti";
  try {
    img.write(missing);
    FAIL("wrote into a missing folder");
  } catch (const mrfluid::io_error& e) {
    CHECK(std::string(e.what()).find(missing.string()) != std::string::npos);
  }
  // A directory squatting on the temporary name makes the open fail: the target keeps its content.
  fs::create_directories(path.string() + ".tmp");
  CHECK_THROWS_WITH_AS(img.write(path), doctest::Contains(path.string().c_str()), mrfluid::io_error);
  CHECK(vtk_test::read_all(path.string()) == before);
  fs::remove(path.string() + ".tmp");
  // Rename onto a directory fails: the error names the path, no .tmp is left behind.
  const fs::path dir_target = scratch("a_directory.vti");
  fs::create_directories(dir_target / "child");
  CHECK_THROWS_WITH_AS(img.write(dir_target), doctest::Contains(dir_target.string().c_str()),
                       mrfluid::io_error);
  CHECK_FALSE(fs::exists(dir_target.string() + ".tmp"));
}

TEST_CASE("write_vtk_particles takes mrfluid::particle_set (2D double, 3D float)") {
  mrfluid::particle_set<2> p2;
  p2.add(Eigen::Vector2d(1.0, 2.0), 1.5e-6, 7000.0);
  p2.add(Eigen::Vector2d(4.0, 2.0), 1.5e-6, 7000.0);
  p2.omega[1] = 3.0;
  const fs::path path2 = scratch("particle_set_2d.vtp");
  mrfluid::write_vtk_particles(path2, p2);
  const auto f2 = vtk_test::parse(path2.string());
  CHECK(f2.find("Piece").attributes.at("NumberOfPoints") == "2");
  CHECK(f2.get("Points").values[3] == 4.0);
  CHECK(f2.get("radius").values[0] == 1.5e-6);
  CHECK(f2.get("omega").values[3 * 1 + 2] == 3.0);
  // chain labels (observe/chains.hpp), as an Int32 array "chain"
  const std::vector<int> chain{0, -1};
  const fs::path labelled = scratch("particle_set_2d_chain.vtp");
  mrfluid::write_vtk_particles(labelled, p2, mrfluid::vtk_encoding::binary, chain);
  const auto fl = vtk_test::parse(labelled.string());
  CHECK(fl.get("chain").type == "Int32");
  CHECK(fl.get("chain").values[1] == -1.0);

  mrfluid::particle_set<3, float> p3;
  p3.add(Eigen::Vector3f(1.0f, 2.0f, 3.0f), 0.5f, 1000.0f);
  p3.moment[0] = Eigen::Vector3f(0.0f, 0.0f, 2.0f);
  const fs::path path3 = scratch("particle_set_3d.vtp");
  mrfluid::write_vtk_particles(path3, p3, mrfluid::vtk_encoding::ascii);
  const auto f3 = vtk_test::parse(path3.string());
  CHECK(f3.get("Points").type == "Float32");
  CHECK(f3.get("Points").values[2] == 3.0);
  CHECK(f3.get("moment").values[2] == 2.0);
  CHECK(f3.get("torque").components == 3);
}
