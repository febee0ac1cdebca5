// VTK XML output: regular grids (.vti ImageData) and particles (.vtp PolyData), for ParaView.
//
//   auto img = mrfluid::vtk_image::lattice({nx, ny, 1}, h);           // 2D: nz = 1; node i at (i + 1/2) h
//   mrfluid::vtk_image any({nx, ny, 1}, {x0, y0, 0.0}, {h, h, h});    // any grid: origin = node (0, 0, 0)
//   img.add_scalar("density", rho);                                 // contiguous, x fastest
//   img.add_vector("velocity", ux, uy);                             // one array per component
//   img.add_vector("force", [&](std::size_t i, std::size_t j) { return std::array{fx(i, j), fy(i, j)}; });
//   img.write("out/fluid_000100.vti");
//
//   mrfluid::write_vtk_particles("out/particles_000100.vtp", particles);   // radius, velocity, ...
//
// Layout: a contiguous field holds one value (or one vector) per grid point with x varying
// fastest, then y, then z: index = i + nx (j + ny k), the VTK order. Any other layout is written
// through a callable f(i, j, k) (or f(i, j) for a 2D grid). Vectors have 2 or 3 components; 2D
// vectors are written with z = 0. Values keep their type: float arrays are written as Float32,
// double as Float64, integers as Int32/Int64/UInt8 and so on.
//
// Encodings: `vtk_encoding::binary` (the default) writes the arrays as raw appended data
// (<AppendedData encoding="raw">, each array preceded by its byte count as a UInt64 header, in
// the machine's byte order, which the file declares); `vtk_encoding::ascii` writes readable text
// with enough digits to round-trip every value.
//
// Fields are copied when added (callables are evaluated then), so the writer holds no reference
// to the caller's data. A file is written to "<path>.tmp" and renamed over <path> only when
// complete: a failed write never leaves a truncated file where a good one was. Errors opening,
// writing or renaming throw mrfluid::io_error naming the path.
#pragma once

#include <array>
#include <bit>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <ostream>
#include <ranges>
#include <span>
#include <sstream>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "mrfluid/core/errors.hpp"
#include "mrfluid/core/sizes.hpp"

namespace mrfluid {

/// How the arrays of a VTK XML file are stored.
enum class vtk_encoding {
  binary,  ///< raw appended data with UInt64 byte-count headers (compact, exact, fast)
  ascii,   ///< text inside each DataArray (readable, round-trip precision)
};

namespace detail::vtk {

template <class T>
constexpr const char* type_name() {
  using U = std::remove_cv_t<T>;
  if constexpr (std::is_same_v<U, float>)
    return "Float32";
  else if constexpr (std::is_same_v<U, double>)
    return "Float64";
  else if constexpr (std::is_same_v<U, std::int8_t>)
    return "Int8";
  else if constexpr (std::is_same_v<U, std::uint8_t>)
    return "UInt8";
  else if constexpr (std::is_same_v<U, std::int16_t>)
    return "Int16";
  else if constexpr (std::is_same_v<U, std::uint16_t>)
    return "UInt16";
  else if constexpr (std::is_same_v<U, std::int32_t>)
    return "Int32";
  else if constexpr (std::is_same_v<U, std::uint32_t>)
    return "UInt32";
  else if constexpr (std::is_same_v<U, std::int64_t>)
    return "Int64";
  else if constexpr (std::is_same_v<U, std::uint64_t>)
    return "UInt64";
  else
    return nullptr;
}

/// The value types a VTK array can hold here (bool and char types are not among them).
template <class T>
concept value_type = (std::is_floating_point_v<T> || std::is_integral_v<T>)&&!std::is_same_v<T, bool> &&
                     (type_name<T>() != nullptr);

/// The type an arithmetic value is stored as: long double is written as double, other
/// integer spellings (long long, unsigned long) map onto the fixed-width type of their size.
template <class T>
using stored_t = std::conditional_t<
    std::is_same_v<T, long double>, double,
    std::conditional_t<
        std::is_floating_point_v<T>, T,
        std::conditional_t<
            std::is_signed_v<T>,
            std::conditional_t<
                sizeof(T) == 8, std::int64_t,
                std::conditional_t<sizeof(T) == 4, std::int32_t,
                                   std::conditional_t<sizeof(T) == 2, std::int16_t, std::int8_t>>>,
            std::conditional_t<
                sizeof(T) == 8, std::uint64_t,
                std::conditional_t<sizeof(T) == 4, std::uint32_t,
                                   std::conditional_t<sizeof(T) == 2, std::uint16_t, std::uint8_t>>>>>>;

template <class T>
concept scalar =
    std::is_arithmetic_v<std::remove_cvref_t<T>> && !std::is_same_v<std::remove_cvref_t<T>, bool>;

/// Compile-time number of components of a small vector type (Eigen fixed-size vector, std::array).
template <class V>
constexpr int static_components() {
  using U = std::remove_cvref_t<V>;
  if constexpr (requires {
                  U::RowsAtCompileTime;
                  U::ColsAtCompileTime;
                }) {
    return static_cast<int>(U::RowsAtCompileTime) * static_cast<int>(U::ColsAtCompileTime);
    // cppcheck-suppress identicalConditionAfterEarlyExit ; two different requires-expressions
  } else if constexpr (requires { std::tuple_size<U>::value; }) {
    return static_cast<int>(std::tuple_size<U>::value);
  } else {
    return 0;
  }
}

/// A 2- or 3-component vector value: Eigen::Vector2d/3f..., std::array<T, 2|3>.
template <class V>
concept small_vector = (static_components<V>() == 2 || static_components<V>() == 3) && requires(const V& v) {
  { v[0] } -> std::convertible_to<double>;
};

template <class V>
using component_t = std::remove_cvref_t<decltype(std::declval<const V&>()[0])>;

/// One named DataArray: raw values in native byte order plus how to print them.
struct data_array {
  std::string name;
  int components = 1;
  const char* type = nullptr;
  std::size_t value_size = 0;
  std::vector<std::byte> bytes;
  void (*print)(std::ostream&, const std::byte*, std::size_t) = nullptr;

  [[nodiscard]] std::size_t values() const noexcept {
    return value_size == 0 ? 0 : bytes.size() / value_size;
  }
};

template <class T>
void print_values(std::ostream& os, const std::byte* data, std::size_t count) {
  if constexpr (std::is_floating_point_v<T>) {
    os << std::setprecision(std::numeric_limits<T>::max_digits10);
  }
  for (std::size_t n = 0; n < count; ++n) {
    T v;
    std::memcpy(&v, data + n * sizeof(T), sizeof(T));
    if (n % 9 == 0)
      os << (n == 0 ? "          " : "\n          ");
    else
      os << ' ';
    if constexpr (sizeof(T) == 1)
      os << static_cast<int>(v);
    else
      os << v;
  }
  os << '\n';
}

template <class T>
data_array make_array(std::string name, int components, std::size_t tuples) {
  data_array a;
  a.name = std::move(name);
  a.components = components;
  a.type = type_name<T>();
  a.value_size = sizeof(T);
  // overflow-checked: a wrapped size would write a tiny file that looks valid
  const std::size_t values = checked_multiply(tuples, static_cast<std::size_t>(components),
                                              "VTK array '" + a.name + "' points", tuples);
  a.bytes.resize(require_allocation(values, sizeof(T), "VTK array '" + a.name + "' points", tuples));
  a.print = &print_values<T>;
  return a;
}

template <class T>
void put(data_array& a, std::size_t index, T value) noexcept {
  std::memcpy(a.bytes.data() + index * sizeof(T), &value, sizeof(T));
}

inline void check_name(const std::string& name, const std::vector<data_array>& existing,
                       std::string_view what) {
  require(!name.empty(), std::string(what) + " name", "\"\"", "must not be empty");
  for (char ch : name) {
    require(ch != '"' && ch != '<' && ch != '>' && ch != '&' && static_cast<unsigned char>(ch) >= 0x20,
            std::string(what) + " name", name, "must not contain '\"', '<', '>', '&' or control characters");
  }
  for (const auto& a : existing) {
    require(a.name != name, std::string(what) + " name", name,
            "is already used by another field of this file");
  }
}

inline void check_size(std::string_view field, std::size_t got, std::size_t expected) {
  if (got != expected) {
    throw_invalid("size of field '" + std::string(field) + "'", got,
                  "must equal the number of points, " + std::to_string(expected));
  }
}

/// Fills a scalar array from a contiguous range.
template <class R>
data_array scalar_from_range(std::string name, const R& values, std::size_t tuples) {
  using T = stored_t<std::remove_cv_t<std::ranges::range_value_t<R>>>;
  check_size(name, static_cast<std::size_t>(std::ranges::size(values)), tuples);
  data_array a = make_array<T>(std::move(name), 1, tuples);
  std::size_t n = 0;
  for (const auto& v : values) put<T>(a, n++, static_cast<T>(v));
  return a;
}

/// Fills a 3-component array from a range of small vectors (2-component ones padded with z = 0).
template <class R>
data_array vector_from_range(std::string name, const R& values, std::size_t tuples) {
  using V = std::ranges::range_value_t<R>;
  using T = stored_t<component_t<V>>;
  constexpr int nc = static_components<V>();
  check_size(name, static_cast<std::size_t>(std::ranges::size(values)), tuples);
  data_array a = make_array<T>(std::move(name), 3, tuples);
  std::size_t n = 0;
  for (const auto& v : values) {
    put<T>(a, 3 * n + 0, static_cast<T>(v[0]));
    put<T>(a, 3 * n + 1, static_cast<T>(v[1]));
    if constexpr (nc == 3)
      put<T>(a, 3 * n + 2, static_cast<T>(v[2]));
    else
      put<T>(a, 3 * n + 2, T(0));
    ++n;
  }
  return a;
}

/// Fills a 3-component array from one range per component (a missing z is written as 0).
template <class RX, class RY, class RZ>
data_array vector_from_components(std::string name, const RX& x, const RY& y, const RZ* z,
                                  std::size_t tuples) {
  using T = stored_t<std::remove_cv_t<std::ranges::range_value_t<RX>>>;
  check_size(name + ".x", static_cast<std::size_t>(std::ranges::size(x)), tuples);
  check_size(name + ".y", static_cast<std::size_t>(std::ranges::size(y)), tuples);
  if (z != nullptr) check_size(name + ".z", static_cast<std::size_t>(std::ranges::size(*z)), tuples);
  data_array a = make_array<T>(std::move(name), 3, tuples);
  const auto* px = std::ranges::data(x);
  const auto* py = std::ranges::data(y);
  for (std::size_t n = 0; n < tuples; ++n) {
    put<T>(a, 3 * n + 0, static_cast<T>(px[n]));
    put<T>(a, 3 * n + 1, static_cast<T>(py[n]));
    put<T>(a, 3 * n + 2, z != nullptr ? static_cast<T>(std::ranges::data(*z)[n]) : T(0));
  }
  return a;
}

/// Fills an array from a callable of the tuple index n (scalar or small-vector result).
template <class F>
data_array from_callable(std::string name, F&& f, std::size_t tuples) {
  using Result = std::remove_cvref_t<std::invoke_result_t<F&, std::size_t>>;
  if constexpr (scalar<Result>) {
    using T = stored_t<Result>;
    data_array a = make_array<T>(std::move(name), 1, tuples);
    for (std::size_t n = 0; n < tuples; ++n) put<T>(a, n, static_cast<T>(f(n)));
    return a;
  } else {
    static_assert(
        small_vector<Result>,
        "mrfluid::vtk: a field callable must return an arithmetic scalar or a 2- or 3-component vector "
        "(Eigen fixed-size vector or std::array)");
    using T = stored_t<component_t<Result>>;
    data_array a = make_array<T>(std::move(name), 3, tuples);
    for (std::size_t n = 0; n < tuples; ++n) {
      const Result v = f(n);
      put<T>(a, 3 * n + 0, static_cast<T>(v[0]));
      put<T>(a, 3 * n + 1, static_cast<T>(v[1]));
      if constexpr (static_components<Result>() == 3)
        put<T>(a, 3 * n + 2, static_cast<T>(v[2]));
      else
        put<T>(a, 3 * n + 2, T(0));
    }
    return a;
  }
}

inline const char* byte_order() {
  return std::endian::native == std::endian::little ? "LittleEndian" : "BigEndian";
}

/// Writes one DataArray element (inline data for ascii, an offset into AppendedData for binary).
inline void write_array_header(std::ostream& os, const data_array& a, vtk_encoding enc, std::uint64_t& offset,
                               std::string_view indent) {
  os << indent << "<DataArray type=\"" << a.type << "\" Name=\"" << a.name << "\" NumberOfComponents=\""
     << a.components << '"';
  if (enc == vtk_encoding::ascii) {
    os << " format=\"ascii\">\n";
    a.print(os, a.bytes.data(), a.values());
    os << indent << "</DataArray>\n";
  } else {
    os << " format=\"appended\" offset=\"" << offset << "\"/>\n";
    offset += sizeof(std::uint64_t) + a.bytes.size();
  }
}

/// The <PointData> element: the first scalar and vector arrays are the active ones; every array's
/// header is written and the array queued (in `order`) for the appended block.
inline void write_point_data(std::ostream& os, const std::vector<data_array>& arrays, vtk_encoding enc,
                             std::uint64_t& offset, std::vector<const data_array*>& order) {
  os << "      <PointData";
  for (int components : {1, 3}) {
    for (const auto& a : arrays) {
      if (a.components == components) {
        os << (components == 1 ? " Scalars=\"" : " Vectors=\"") << a.name << '"';
        break;
      }
    }
  }
  os << ">\n";
  for (const auto& a : arrays) {
    write_array_header(os, a, enc, offset, "        ");
    order.push_back(&a);
  }
  os << "      </PointData>\n";
}

inline void write_appended(std::ostream& os, const std::vector<const data_array*>& arrays) {
  os << "  <AppendedData encoding=\"raw\">\n   _";
  for (const data_array* a : arrays) {
    const std::uint64_t n = a->bytes.size();
    os.write(reinterpret_cast<const char*>(&n), sizeof n);
    if (n != 0) os.write(reinterpret_cast<const char*>(a->bytes.data()), static_cast<std::streamsize>(n));
  }
  os << "\n  </AppendedData>\n";
}

/// Writes via "<path>.tmp" and a rename; body(ostream&) writes the content.
template <class Body>
void write_atomically(const std::filesystem::path& path, Body&& body) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) {
      throw io_error("mrfluid: cannot open VTK file '" + path.string() + "' for writing (temporary file '" +
                     tmp.string() + "')");
    }
    body(out);
    out.flush();
    if (!out) {
      out.close();
      std::error_code ignored;
      std::filesystem::remove(tmp, ignored);
      throw io_error("mrfluid: writing VTK file '" + path.string() + "' failed");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw io_error("mrfluid: cannot rename '" + tmp.string() + "' to VTK file '" + path.string() +
                   "': " + ec.message());
  }
}

inline void write_numbers(std::ostream& os, const std::array<double, 3>& v) {
  os << std::setprecision(std::numeric_limits<double>::max_digits10) << v[0] << ' ' << v[1] << ' ' << v[2];
}

}  // namespace detail::vtk

/// A regular 2D or 3D grid with named point fields, written as VTK XML ImageData (.vti).
class vtk_image {
 public:
  /// points: nodes along x, y, z (nz = 1 for a 2D grid); origin: position of node (0, 0, 0);
  /// spacing: distance between nodes along each axis (use h for the z spacing of a 2D grid too).
  /// For a lattice field use vtk_image::lattice (origin h/2: the default origin 0 puts every
  /// node half a spacing off the lattice's node-centred cells and off the particles).
  explicit vtk_image(std::array<std::size_t, 3> points, std::array<double, 3> origin = {0.0, 0.0, 0.0},
                     std::array<double, 3> spacing = {1.0, 1.0, 1.0})
      : points_(points), origin_(origin), spacing_(spacing) {
    static constexpr std::array<const char*, 3> names{"points[0] (nx)", "points[1] (ny)", "points[2] (nz)"};
    static constexpr std::array<const char*, 3> spacing_names{"spacing[0]", "spacing[1]", "spacing[2]"};
    for (std::size_t a = 0; a < 3; ++a) {
      require(points_[a] >= 1, names[a], points_[a], "a grid needs at least one node along each axis");
      require(spacing_[a] > 0.0 && spacing_[a] < std::numeric_limits<double>::infinity(), spacing_names[a],
              spacing_[a], "must be positive and finite");
    }
    // every field holds size() values: the product must not overflow (nor the bytes of a vector
    // field, 3 doubles per point)
    const std::size_t n = checked_product(points_, "points");
    (void)checked_multiply(n, 3 * sizeof(double), "points", detail::extent_text(points_));
  }

  /// A grid of lattice nodes in the library's convention: the lattice fills [0, n h) along
  /// each axis with node i at the centre (i + 1/2) h of its cell [i h, (i + 1) h)
  /// (coupling/solid_fraction.hpp), so n nodes span n h. The origin is therefore h/2 along each
  /// axis, except along z of a 2D grid (nz = 1), whose plane is z = 0 (the particles' plane in
  /// write_vtk_particles). h = 1 writes lattice units; the physical h writes metres.
  [[nodiscard]] static vtk_image lattice(std::array<std::size_t, 3> points, double h = 1.0) {
    const double half = 0.5 * h;
    return vtk_image(points, {half, half, points[2] == 1 ? 0.0 : half}, {h, h, h});
  }

  [[nodiscard]] std::size_t size() const noexcept { return points_[0] * points_[1] * points_[2]; }
  [[nodiscard]] const std::array<std::size_t, 3>& points() const noexcept { return points_; }
  [[nodiscard]] const std::array<double, 3>& origin() const noexcept { return origin_; }
  [[nodiscard]] const std::array<double, 3>& spacing() const noexcept { return spacing_; }
  [[nodiscard]] std::size_t fields() const noexcept { return arrays_.size(); }

  /// A scalar field from a contiguous range of size() values, x fastest.
  template <std::ranges::contiguous_range R>
  requires detail::vtk::scalar<std::ranges::range_value_t<R>> vtk_image& add_scalar(std::string name,
                                                                                    const R& values) {
    detail::vtk::check_name(name, arrays_, "field");
    arrays_.push_back(detail::vtk::scalar_from_range(std::move(name), values, size()));
    return *this;
  }

  /// A scalar field from f(i, j, k) (or f(i, j) on a 2D grid).
  template <class F>
  requires(!std::ranges::range<F>) vtk_image& add_scalar(std::string name, F&& f) {
    detail::vtk::check_name(name, arrays_, "field");
    using R = std::remove_cvref_t<decltype(call(f, 0))>;
    static_assert(detail::vtk::scalar<R>,
                  "vtk_image::add_scalar: the callable must return an arithmetic value");
    arrays_.push_back(detail::vtk::from_callable(
        std::move(name), [&](std::size_t n) { return call(f, n); }, size()));
    return *this;
  }

  /// A vector field from a contiguous range of size() small vectors (2D vectors padded with z = 0).
  template <std::ranges::contiguous_range R>
  requires detail::vtk::small_vector<std::ranges::range_value_t<R>> vtk_image& add_vector(std::string name,
                                                                                          const R& values) {
    detail::vtk::check_name(name, arrays_, "field");
    arrays_.push_back(detail::vtk::vector_from_range(std::move(name), values, size()));
    return *this;
  }

  /// A vector field from one contiguous array per component (structure of arrays); z = 0.
  template <std::ranges::contiguous_range RX, std::ranges::contiguous_range RY>
  requires detail::vtk::scalar<std::ranges::range_value_t<RX>> &&
      detail::vtk::scalar<std::ranges::range_value_t<RY>>
          vtk_image& add_vector(std::string name, const RX& x, const RY& y) {
    detail::vtk::check_name(name, arrays_, "field");
    arrays_.push_back(
        detail::vtk::vector_from_components(std::move(name), x, y, static_cast<const RX*>(nullptr), size()));
    return *this;
  }

  /// A vector field from one contiguous array per component (structure of arrays).
  template <std::ranges::contiguous_range RX, std::ranges::contiguous_range RY,
            std::ranges::contiguous_range RZ>
  requires detail::vtk::scalar<std::ranges::range_value_t<RX>> &&
      detail::vtk::scalar<std::ranges::range_value_t<RY>> &&
      detail::vtk::scalar<std::ranges::range_value_t<RZ>>
          vtk_image& add_vector(std::string name, const RX& x, const RY& y, const RZ& z) {
    detail::vtk::check_name(name, arrays_, "field");
    arrays_.push_back(detail::vtk::vector_from_components(std::move(name), x, y, &z, size()));
    return *this;
  }

  /// A vector field from f(i, j, k) (or f(i, j) on a 2D grid) returning a 2- or 3-component vector.
  template <class F>
  requires(!std::ranges::range<F>) vtk_image& add_vector(std::string name, F&& f) {
    detail::vtk::check_name(name, arrays_, "field");
    using R = std::remove_cvref_t<decltype(call(f, 0))>;
    static_assert(detail::vtk::small_vector<R>,
                  "vtk_image::add_vector: the callable must return a 2- or 3-component vector");
    arrays_.push_back(detail::vtk::from_callable(
        std::move(name), [&](std::size_t n) { return call(f, n); }, size()));
    return *this;
  }

  /// Writes the grid as a .vti file (atomically: "<path>.tmp", then rename).
  void write(const std::filesystem::path& path, vtk_encoding encoding = vtk_encoding::binary) const {
    detail::vtk::write_atomically(path, [&](std::ostream& os) { write_to(os, encoding); });
  }

  /// Writes the file content to a stream (what write() puts in the file).
  void write_to(std::ostream& os, vtk_encoding encoding = vtk_encoding::binary) const {
    std::ostringstream extent;
    extent << "0 " << points_[0] - 1 << " 0 " << points_[1] - 1 << " 0 " << points_[2] - 1;
    os << "<?xml version=\"1.0\"?>\n"
       << "<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"" << detail::vtk::byte_order()
       << "\" header_type=\"UInt64\">\n"
       << "  <ImageData WholeExtent=\"" << extent.str() << "\" Origin=\"";
    detail::vtk::write_numbers(os, origin_);
    os << "\" Spacing=\"";
    detail::vtk::write_numbers(os, spacing_);
    os << "\" Direction=\"1 0 0 0 1 0 0 0 1\">\n"
       << "    <Piece Extent=\"" << extent.str() << "\">\n";
    std::uint64_t offset = 0;
    std::vector<const detail::vtk::data_array*> order;
    detail::vtk::write_point_data(os, arrays_, encoding, offset, order);
    os << "      <CellData>\n      </CellData>\n"
       << "    </Piece>\n"
       << "  </ImageData>\n";
    if (encoding == vtk_encoding::binary) detail::vtk::write_appended(os, order);
    os << "</VTKFile>\n";
  }

 private:
  template <class F>
  decltype(auto) call(F& f, std::size_t n) const {
    const std::size_t i = n % points_[0];
    const std::size_t j = (n / points_[0]) % points_[1];
    const std::size_t k = n / (points_[0] * points_[1]);
    if constexpr (std::is_invocable_v<F&, std::size_t, std::size_t, std::size_t>) {
      return f(i, j, k);
    } else {
      static_assert(std::is_invocable_v<F&, std::size_t, std::size_t>,
                    "vtk_image: a field callable takes (i, j, k), or (i, j) on a 2D grid");
      require(points_[2] == 1, "points[2] (nz)", points_[2],
              "a field callable f(i, j) needs a 2D grid (nz = 1)");
      (void)k;
      return f(i, j);
    }
  }

  std::array<std::size_t, 3> points_;
  std::array<double, 3> origin_;
  std::array<double, 3> spacing_;
  std::vector<detail::vtk::data_array> arrays_;
};

/// Points with named scalar and vector fields, written as VTK XML PolyData (.vtp): one vertex
/// per point, so ParaView shows them at once (use the Point Gaussian representation with the
/// "radius" array as scale for spheres).
class vtk_points {
 public:
  /// Positions from a contiguous range of 2- or 3-component vectors (2D positions get z = 0).
  template <std::ranges::contiguous_range R>
  requires detail::vtk::small_vector<std::ranges::range_value_t<R>>
  explicit vtk_points(const R& positions)
      : size_(static_cast<std::size_t>(std::ranges::size(positions))),
        points_(detail::vtk::vector_from_range("Points", positions,
                                               static_cast<std::size_t>(std::ranges::size(positions)))) {}

  /// n positions from a callable f(p), p = 0..n-1, returning a 2- or 3-component vector.
  template <class F>
  requires(!std::ranges::range<F>) && std::invocable<F&, std::size_t> vtk_points(std::size_t n, F&& position)
      : size_(n),
  points_(detail::vtk::from_callable("Points", position, n)) {
    static_assert(detail::vtk::small_vector<std::remove_cvref_t<std::invoke_result_t<F&, std::size_t>>>,
                  "vtk_points: the position callable must return a 2- or 3-component vector");
  }

  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] std::size_t fields() const noexcept { return arrays_.size(); }

  /// A scalar per point, from a contiguous range of size() values.
  template <std::ranges::contiguous_range R>
  requires detail::vtk::scalar<std::ranges::range_value_t<R>> vtk_points& add_scalar(std::string name,
                                                                                     const R& values) {
    detail::vtk::check_name(name, arrays_, "field");
    arrays_.push_back(detail::vtk::scalar_from_range(std::move(name), values, size_));
    return *this;
  }

  /// A scalar per point from f(p).
  template <class F>
  requires(!std::ranges::range<F>) && std::invocable<F&, std::size_t> vtk_points& add_scalar(std::string name,
                                                                                             F&& f) {
    static_assert(detail::vtk::scalar<std::invoke_result_t<F&, std::size_t>>,
                  "vtk_points::add_scalar: the callable must return an arithmetic value");
    detail::vtk::check_name(name, arrays_, "field");
    arrays_.push_back(detail::vtk::from_callable(std::move(name), f, size_));
    return *this;
  }

  /// A vector per point, from a contiguous range of size() small vectors (2D: z = 0).
  template <std::ranges::contiguous_range R>
  requires detail::vtk::small_vector<std::ranges::range_value_t<R>> vtk_points& add_vector(std::string name,
                                                                                           const R& values) {
    detail::vtk::check_name(name, arrays_, "field");
    arrays_.push_back(detail::vtk::vector_from_range(std::move(name), values, size_));
    return *this;
  }

  /// A vector per point from f(p), returning a 2- or 3-component vector.
  template <class F>
  requires(!std::ranges::range<F>) && std::invocable<F&, std::size_t> vtk_points& add_vector(std::string name,
                                                                                             F&& f) {
    static_assert(detail::vtk::small_vector<std::remove_cvref_t<std::invoke_result_t<F&, std::size_t>>>,
                  "vtk_points::add_vector: the callable must return a 2- or 3-component vector");
    detail::vtk::check_name(name, arrays_, "field");
    arrays_.push_back(detail::vtk::from_callable(std::move(name), f, size_));
    return *this;
  }

  /// Writes the points as a .vtp file (atomically: "<path>.tmp", then rename).
  void write(const std::filesystem::path& path, vtk_encoding encoding = vtk_encoding::binary) const {
    detail::vtk::write_atomically(path, [&](std::ostream& os) { write_to(os, encoding); });
  }

  /// Writes the file content to a stream (what write() puts in the file).
  void write_to(std::ostream& os, vtk_encoding encoding = vtk_encoding::binary) const {
    // One vertex cell per point: connectivity 0..n-1, offsets 1..n.
    detail::vtk::data_array connectivity = detail::vtk::make_array<std::int64_t>("connectivity", 1, size_);
    detail::vtk::data_array offsets = detail::vtk::make_array<std::int64_t>("offsets", 1, size_);
    for (std::size_t p = 0; p < size_; ++p) {
      detail::vtk::put<std::int64_t>(connectivity, p, static_cast<std::int64_t>(p));
      detail::vtk::put<std::int64_t>(offsets, p, static_cast<std::int64_t>(p + 1));
    }
    std::uint64_t offset = 0;
    std::vector<const detail::vtk::data_array*> order;
    os << "<?xml version=\"1.0\"?>\n"
       << "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"" << detail::vtk::byte_order()
       << "\" header_type=\"UInt64\">\n"
       << "  <PolyData>\n"
       << "    <Piece NumberOfPoints=\"" << size_ << "\" NumberOfVerts=\"" << size_
       << "\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n";
    detail::vtk::write_point_data(os, arrays_, encoding, offset, order);
    os << "      <Points>\n";
    detail::vtk::write_array_header(os, points_, encoding, offset, "        ");
    order.push_back(&points_);
    os << "      </Points>\n"
       << "      <Verts>\n";
    detail::vtk::write_array_header(os, connectivity, encoding, offset, "        ");
    order.push_back(&connectivity);
    detail::vtk::write_array_header(os, offsets, encoding, offset, "        ");
    order.push_back(&offsets);
    os << "      </Verts>\n"
       << "    </Piece>\n"
       << "  </PolyData>\n";
    if (encoding == vtk_encoding::binary) detail::vtk::write_appended(os, order);
    os << "</VTKFile>\n";
  }

 private:
  std::size_t size_;
  detail::vtk::data_array points_;
  std::vector<detail::vtk::data_array> arrays_;
};

/// Writes a particle set (anything with position, radius, velocity, force and moment vectors of
/// equal length, such as mrfluid::particle_set) as a .vtp snapshot. Fields written: radius,
/// velocity, force, moment, and omega and torque when present (a 2D scalar omega/torque is
/// written as the z-component of a vector), mass when present, and `chain` (Int32, the chain
/// label per particle, -1 isolated: observe/chains.hpp) when labels are given.
template <class Particles>
requires requires(const Particles& p) {
  p.position;
  p.radius;
  p.velocity;
  p.force;
  p.moment;
}
void write_vtk_particles(const std::filesystem::path& path, const Particles& particles,
                         vtk_encoding encoding = vtk_encoding::binary, std::span<const int> chain = {}) {
  vtk_points out(particles.position);
  out.add_scalar("radius", particles.radius);
  out.add_vector("velocity", particles.velocity);
  out.add_vector("force", particles.force);
  out.add_vector("moment", particles.moment);
  const auto add_angular = [&](const std::string& name, const auto& values) {
    using V = std::ranges::range_value_t<std::remove_cvref_t<decltype(values)>>;
    if constexpr (detail::vtk::scalar<V>) {
      const auto* data = std::ranges::data(values);
      detail::vtk::check_size(name, std::ranges::size(values), out.size());
      out.add_vector(name, [data](std::size_t p) { return std::array<V, 3>{V(0), V(0), data[p]}; });
    } else {
      out.add_vector(name, values);
    }
  };
  if constexpr (requires { particles.omega; }) add_angular("omega", particles.omega);
  if constexpr (requires { particles.torque; }) add_angular("torque", particles.torque);
  if constexpr (requires { particles.mass; }) out.add_scalar("mass", particles.mass);
  if (!chain.empty()) out.add_scalar("chain", chain);
  out.write(path, encoding);
}

/// A ParaView collection (.pvd): the time of each snapshot and its file, so ParaView plays
/// a series. Paths are written as given (make them relative to the .pvd's folder).
inline void write_vtk_series(const std::filesystem::path& path,
                             const std::vector<std::pair<double, std::string>>& snapshots) {
  for (const auto& [time, file] : snapshots) {
    for (char ch : file) {
      require(ch != '"' && ch != '<' && ch != '>' && ch != '&', "snapshot file", file,
              "must not contain '\"', '<', '>' or '&'");
    }
    (void)time;
  }
  detail::vtk::write_atomically(path, [&](std::ostream& os) {
    os << "<?xml version=\"1.0\"?>\n"
       << "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"" << detail::vtk::byte_order() << "\">\n"
       << "  <Collection>\n";
    os << std::setprecision(std::numeric_limits<double>::max_digits10);
    for (const auto& [time, file] : snapshots) {
      os << "    <DataSet timestep=\"" << time << "\" part=\"0\" file=\"" << file << "\"/>\n";
    }
    os << "  </Collection>\n</VTKFile>\n";
  });
}

}  // namespace mrfluid
