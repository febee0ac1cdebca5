// Checkpoint files: a versioned binary container of named arrays.
//
// Layout (little-endian, as written by the host; the reader refuses a foreign byte order):
//   magic        8 bytes  "MRFCKPT1"
//   version      u32      checkpoint_format_version
//   byte order   u32      0x01020304 as written by the host
//   sections     u64      number of sections
//   per section: u32 name length, name bytes, u32 type code (see scalar_code), u64 element
//                count, then count * sizeof(type) raw bytes
//   checksum     u64      FNV-1a over every byte before it
// A checkpoint is written to "<path>.tmp" and renamed over <path> only when complete, so a crash or
// a full disk never leaves a half-written file where a valid one was.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "mrfluid/core/checksum.hpp"
#include "mrfluid/core/errors.hpp"

namespace mrfluid {

inline constexpr std::uint32_t checkpoint_format_version = 1;

namespace detail {

inline constexpr char checkpoint_magic[8] = {'M', 'R', 'F', 'C', 'K', 'P', 'T', '1'};
inline constexpr std::uint32_t checkpoint_byte_order = 0x01020304u;

template <class T>
constexpr std::uint32_t scalar_code() {
  if constexpr (std::is_same_v<T, float>)
    return 1;
  else if constexpr (std::is_same_v<T, double>)
    return 2;
  else if constexpr (std::is_same_v<T, std::int64_t>)
    return 3;
  else if constexpr (std::is_same_v<T, std::uint64_t>)
    return 4;
  else if constexpr (std::is_same_v<T, std::int32_t>)
    return 5;
  else if constexpr (std::is_same_v<T, std::uint32_t>)
    return 6;
  else if constexpr (std::is_same_v<T, std::uint8_t>)
    return 7;
  else
    static_assert(sizeof(T) == 0, "checkpoint: unsupported scalar type");
}

// Scalars of an array of scalars or of Eigen fixed-size vectors (stored contiguously, no padding).
template <class T>
struct element_traits {
  using scalar = T;
  static constexpr std::size_t scalars = 1;
};
template <class S, int R, int C, int O, int MR, int MC>
struct element_traits<Eigen::Matrix<S, R, C, O, MR, MC>> {
  static_assert(R > 0 && C > 0, "checkpoint: only fixed-size Eigen types");
  using scalar = S;
  static constexpr std::size_t scalars = static_cast<std::size_t>(R * C);
};

}  // namespace detail

/// Collects named arrays, then writes them atomically.
class checkpoint_writer {
 public:
  template <class T>
  void add(const std::string& name, std::span<const T> values) {
    using traits = detail::element_traits<T>;
    using S = typename traits::scalar;
    static_assert(sizeof(T) == sizeof(S) * traits::scalars, "checkpoint: element has padding");
    section s;
    s.type = detail::scalar_code<S>();
    s.count = values.size() * traits::scalars;
    s.bytes.resize(values.size_bytes());
    if (!values.empty()) std::memcpy(s.bytes.data(), values.data(), values.size_bytes());
    require(!sections_.contains(name), "checkpoint section", name, "added twice");
    sections_.emplace(name, std::move(s));
  }
  template <class T>
  void add(const std::string& name, const std::vector<T>& values) {
    add(name, std::span<const T>(values));
  }
  template <class T>
  requires std::is_arithmetic_v<T>
  void add_scalar(const std::string& name, T value) { add(name, std::span<const T>(&value, 1)); }

  /// Writes "<path>.tmp" then renames it over path; throws io_error naming the path on failure.
  void write(const std::filesystem::path& path) const {
    const std::filesystem::path tmp = path.string() + ".tmp";
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      if (!out) throw io_error("mrfluid: cannot open checkpoint file '" + tmp.string() + "' for writing");
      detail::fnv1a sum;
      auto put = [&](const void* data, std::size_t n) {
        out.write(static_cast<const char*>(data), static_cast<std::streamsize>(n));
        sum.add(data, n);
      };
      put(detail::checkpoint_magic, sizeof detail::checkpoint_magic);
      put(&checkpoint_format_version, sizeof checkpoint_format_version);
      put(&detail::checkpoint_byte_order, sizeof detail::checkpoint_byte_order);
      const std::uint64_t n = sections_.size();
      put(&n, sizeof n);
      for (const auto& [name, s] : sections_) {
        const auto len = static_cast<std::uint32_t>(name.size());
        put(&len, sizeof len);
        put(name.data(), name.size());
        put(&s.type, sizeof s.type);
        put(&s.count, sizeof s.count);
        put(s.bytes.data(), s.bytes.size());
      }
      out.write(reinterpret_cast<const char*>(&sum.hash), sizeof sum.hash);
      out.flush();
      if (!out) {
        out.close();
        std::error_code ignored;
        std::filesystem::remove(tmp, ignored);
        throw io_error("mrfluid: writing checkpoint file '" + tmp.string() + "' failed");
      }
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
      std::error_code ignored;
      std::filesystem::remove(tmp, ignored);
      throw io_error("mrfluid: cannot rename '" + tmp.string() + "' to '" + path.string() +
                     "': " + ec.message());
    }
  }

 private:
  struct section {
    std::uint32_t type = 0;
    std::uint64_t count = 0;
    std::vector<char> bytes;
  };
  std::map<std::string, section> sections_;
};

/// Reads and validates a checkpoint (magic, version, byte order, checksum) when constructed.
class checkpoint_reader {
 public:
  explicit checkpoint_reader(const std::filesystem::path& path) : path_(path.string()) {
    std::ifstream in(path, std::ios::binary);
    if (!in) fail("cannot open file");
    std::vector<char> data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (data.size() < sizeof detail::checkpoint_magic + 16 + 8) fail("file too short");
    detail::fnv1a sum;
    sum.add(data.data(), data.size() - 8);
    std::uint64_t stored = 0;
    std::memcpy(&stored, data.data() + data.size() - 8, 8);
    std::size_t pos = 0;
    const std::size_t end = data.size() - 8;  // the checksum follows the sections
    // every length read from the file is compared with what is left before it is used (in a
    // form that cannot overflow), so no stored length can make the reader allocate or read
    // past the end
    auto get = [&](void* dst, std::size_t n) {
      if (n > end - pos) fail("truncated section");
      std::memcpy(dst, data.data() + pos, n);
      pos += n;
    };
    char magic[8];
    get(magic, 8);
    if (std::memcmp(magic, detail::checkpoint_magic, 8) != 0) fail("not an mrfluid checkpoint (bad magic)");
    std::uint32_t version = 0, order = 0;
    get(&version, 4);
    get(&order, 4);
    if (order != detail::checkpoint_byte_order) fail("written on a machine of another byte order");
    if (version != checkpoint_format_version)
      fail("format version " + std::to_string(version) + ", this build reads version " +
           std::to_string(checkpoint_format_version));
    if (stored != sum.hash) fail("checksum mismatch (file corrupted)");
    std::uint64_t n = 0;
    get(&n, 8);
    // a section takes at least 16 bytes (name length, type, count)
    if (n > (end - pos) / 16) fail("section count " + std::to_string(n) + " exceeds what the file can hold");
    for (std::uint64_t k = 0; k < n; ++k) {
      std::uint32_t len = 0;
      get(&len, 4);
      if (len > end - pos) fail("section name length " + std::to_string(len) + " runs past the end");
      std::string name(len, '\0');
      get(name.data(), len);
      entry e;
      get(&e.type, 4);
      get(&e.count, 8);
      e.offset = pos;
      const std::size_t size = type_size(e.type);
      if (e.count > (end - pos) / size)
        fail("section '" + name + "' holds " + std::to_string(e.count) + " values of " +
             std::to_string(size) + " bytes, more than the " + std::to_string(end - pos) +
             " bytes left in the file");
      pos += static_cast<std::size_t>(e.count) * size;
      if (!entries_.emplace(std::move(name), e).second) fail("a section name appears twice");
    }
    if (pos != end) fail(std::to_string(end - pos) + " bytes after the last section");
    data_ = std::move(data);
  }

  [[nodiscard]] bool has(const std::string& name) const { return entries_.contains(name); }

  /// Copies section `name` into `out`, which must have exactly the stored size and type.
  template <class T>
  void read(const std::string& name, std::span<T> out) const {
    using traits = detail::element_traits<T>;
    using S = typename traits::scalar;
    const entry& e = find(name);
    if (e.type != detail::scalar_code<S>()) fail("section '" + name + "' has another element type");
    if (e.count != out.size() * traits::scalars)
      fail("section '" + name + "' holds " + std::to_string(e.count) + " values, expected " +
           std::to_string(out.size() * traits::scalars));
    if (!out.empty()) std::memcpy(static_cast<void*>(out.data()), data_.data() + e.offset, out.size_bytes());
  }
  template <class T>
  void read(const std::string& name, std::vector<T>& out) const {
    using traits = detail::element_traits<T>;
    out.resize(static_cast<std::size_t>(find(name).count / traits::scalars));
    read(name, std::span<T>(out));
  }
  template <class T>
  requires std::is_arithmetic_v<T>
  [[nodiscard]] T scalar(const std::string& name) const {
    T value{};
    read(name, std::span<T>(&value, 1));
    return value;
  }

 private:
  struct entry {
    std::uint32_t type = 0;
    std::uint64_t count = 0;
    std::size_t offset = 0;
  };
  [[noreturn]] void fail(const std::string& why) const {
    throw io_error("mrfluid: checkpoint '" + path_ + "': " + why);
  }
  const entry& find(const std::string& name) const {
    const auto it = entries_.find(name);
    if (it == entries_.end()) fail("no section '" + name + "'");
    return it->second;
  }
  std::size_t type_size(std::uint32_t code) const {
    switch (code) {
      case 1:
        return 4;
      case 2:
        return 8;
      case 3:
        return 8;
      case 4:
        return 8;
      case 5:
        return 4;
      case 6:
        return 4;
      case 7:
        return 1;
      default:
        fail("unknown element type code " + std::to_string(code));
    }
  }
  std::string path_;
  std::map<std::string, entry> entries_;
  std::vector<char> data_;
};

}  // namespace mrfluid
