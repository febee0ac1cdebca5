// A minimal reader for the VTK XML files mrfluid writes, for tests only: it parses elements and
// attributes (no entities, no comments), inline ascii arrays and raw appended arrays.
#pragma once

#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace vtk_test {

struct element {
  std::string tag;
  std::map<std::string, std::string> attributes;
  std::string text;       // the text up to the first child or the end tag
  std::string parent;     // the enclosing element's tag
  std::size_t depth = 0;  // 0 for the root
};

struct array {
  std::string name, type, parent;
  int components = 1;
  std::vector<double> values;
};

struct file {
  std::vector<element> elements;
  std::vector<array> arrays;

  [[nodiscard]] const element& find(const std::string& tag) const {
    for (const auto& e : elements)
      if (e.tag == tag) return e;
    throw std::runtime_error("no element <" + tag + ">");
  }
  [[nodiscard]] std::size_t count(const std::string& tag) const {
    std::size_t n = 0;
    for (const auto& e : elements) n += e.tag == tag ? 1 : 0;
    return n;
  }
  [[nodiscard]] const array& get(const std::string& name) const {
    for (const auto& a : arrays)
      if (a.name == name) return a;
    throw std::runtime_error("no DataArray '" + name + "'");
  }
};

inline std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

template <class T>
std::vector<double> decode(const std::string& raw, std::size_t at, std::uint64_t bytes) {
  std::vector<double> out(bytes / sizeof(T));
  for (std::size_t n = 0; n < out.size(); ++n) {
    T v;
    std::memcpy(&v, raw.data() + at + n * sizeof(T), sizeof(T));
    out[n] = static_cast<double>(v);
  }
  return out;
}

inline std::vector<double> decode(const std::string& type, const std::string& raw, std::size_t at,
                                  std::uint64_t bytes) {
  if (type == "Float32") return decode<float>(raw, at, bytes);
  if (type == "Float64") return decode<double>(raw, at, bytes);
  if (type == "Int32") return decode<std::int32_t>(raw, at, bytes);
  if (type == "Int64") return decode<std::int64_t>(raw, at, bytes);
  if (type == "UInt8") return decode<std::uint8_t>(raw, at, bytes);
  if (type == "UInt64") return decode<std::uint64_t>(raw, at, bytes);
  throw std::runtime_error("type " + type + " not handled by the test reader");
}

inline file parse(const std::string& path) {
  const std::string raw = read_all(path);
  file f;
  // The appended block starts after '_' following <AppendedData ...>; it is binary, cut it off.
  std::size_t xml_end = raw.size();
  std::size_t data_start = std::string::npos;
  if (const auto a = raw.find("<AppendedData"); a != std::string::npos) {
    data_start = raw.find('_', a) + 1;
    xml_end = a;
  }
  std::vector<std::string> stack;
  std::size_t pos = 0;
  while ((pos = raw.find('<', pos)) < xml_end) {
    const std::size_t close = raw.find('>', pos);
    std::string inside = raw.substr(pos + 1, close - pos - 1);
    pos = close + 1;
    if (inside.empty() || inside[0] == '?') continue;
    if (inside[0] == '/') {
      if (stack.empty() || stack.back() != inside.substr(1))
        throw std::runtime_error("mismatched </" + inside + ">");
      stack.pop_back();
      continue;
    }
    const bool self_closing = inside.back() == '/';
    if (self_closing) inside.pop_back();
    element e;
    std::istringstream is(inside);
    is >> e.tag;
    std::string rest;
    std::getline(is, rest, '\0');
    std::size_t p = 0;
    while ((p = rest.find('=', p)) != std::string::npos) {
      std::size_t k = p;
      while (k > 0 && rest[k - 1] != ' ' && rest[k - 1] != '\n') --k;
      const std::string key = rest.substr(k, p - k);
      const std::size_t q1 = rest.find('"', p);
      const std::size_t q2 = rest.find('"', q1 + 1);
      e.attributes[key] = rest.substr(q1 + 1, q2 - q1 - 1);
      p = q2 + 1;
    }
    e.parent = stack.empty() ? "" : stack.back();
    e.depth = stack.size();
    e.text = raw.substr(pos, raw.find('<', pos) - pos);
    if (!self_closing) stack.push_back(e.tag);
    f.elements.push_back(e);
  }
  if (data_start != std::string::npos) stack.pop_back();  // VTKFile, closed after the appended data
  if (data_start == std::string::npos && !stack.empty())
    throw std::runtime_error("unclosed <" + stack.back() + ">");
  if (data_start != std::string::npos && raw.find("</AppendedData>") == std::string::npos)
    throw std::runtime_error("no </AppendedData>");
  for (const auto& e : f.elements) {
    if (e.tag != "DataArray") continue;
    array a;
    a.name = e.attributes.at("Name");
    a.type = e.attributes.at("type");
    a.parent = e.parent;
    a.components = std::stoi(e.attributes.at("NumberOfComponents"));
    if (e.attributes.at("format") == "ascii") {
      std::istringstream is(e.text);
      std::string token;
      while (is >> token) a.values.push_back(std::stod(token));
    } else {
      const std::size_t at = data_start + std::stoull(e.attributes.at("offset"));
      std::uint64_t bytes = 0;
      std::memcpy(&bytes, raw.data() + at, sizeof bytes);
      a.values = decode(a.type, raw, at + sizeof bytes, bytes);
    }
    f.arrays.push_back(a);
  }
  return f;
}

}  // namespace vtk_test
