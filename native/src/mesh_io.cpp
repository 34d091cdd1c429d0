#include "meshseg/mesh_io.h"

#include "meshseg/errors.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

// Our own small readers instead of OpenMesh::IO: OpenMesh's readers repair what they cannot
// add (duplicating vertices of non-manifold faces, dropping faces), which would silently change
// the user's mesh and the face numbering the ground-truth labels refer to.

namespace meshseg {
namespace {

struct PolygonSoup {
  std::vector<double> xyz;
  std::vector<std::vector<long long>> polygons;
};

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw InvalidInput(path + ": " + what);
}

/// Most vertices, faces or elements a file may claim: indices are int32.
constexpr long long kMaxCount = std::numeric_limits<std::int32_t>::max();

/// The file's size in bytes; the largest value when it cannot be known (not a regular file),
/// which leaves the count limit alone to bound what a header may claim.
std::uintmax_t file_size_of(const std::string& path) {
  std::error_code error;
  const std::uintmax_t size = std::filesystem::file_size(path, error);
  return error ? std::numeric_limits<std::uintmax_t>::max() : size;
}

/// Refuses a count from a header before anything is allocated for it: above kMaxCount, or
/// more items than `room` bytes of the file can hold at `min_bytes` each.
void check_claimed_count(const std::string& path, long long count, const std::string& what,
                         long long min_bytes, std::uintmax_t room, std::uintmax_t file_size) {
  const std::string claim = "the header claims " + std::to_string(count) + " " + what;
  if (count > kMaxCount)
    fail(path, claim + ", more than the limit of " + std::to_string(kMaxCount) +
                   " (the file has " + std::to_string(file_size) + " bytes)");
  if (min_bytes > 0 &&
      static_cast<std::uintmax_t>(count) > room / static_cast<std::uintmax_t>(min_bytes))
    fail(path, claim + ", more than a file of " + std::to_string(file_size) +
                   " bytes can hold (at least " + std::to_string(min_bytes) + " bytes each)");
}

std::string lower_extension(const std::string& path) {
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos) return {};
  std::string ext = path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

/// The whole stream (a file: read at once; anything else: to its end).
std::string read_all(std::istream& in, std::uintmax_t file_size) {
  std::string text;
  if (file_size != std::numeric_limits<std::uintmax_t>::max() &&
      file_size < static_cast<std::uintmax_t>(std::numeric_limits<std::streamsize>::max())) {
    text.resize(static_cast<size_t>(file_size));
    in.read(text.data(), static_cast<std::streamsize>(file_size));
    text.resize(static_cast<size_t>(in.gcount()));
    if (in.gcount() < static_cast<std::streamsize>(file_size)) return text;
  }
  in.clear();
  std::ostringstream rest;
  rest << in.rdbuf();  // a file that grew meanwhile, or a pipe
  return text + rest.str();
}

/// The lines of a text, split as std::getline splits them (a last line without a newline is
/// a line; nothing after a final newline is not).
class LineReader {
 public:
  explicit LineReader(std::string_view text) : text_(text) {}
  bool next(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    const size_t end = text_.find('\n', pos_);
    const size_t stop = end == std::string_view::npos ? text_.size() : end;
    line = text_.substr(pos_, stop - pos_);
    pos_ = end == std::string_view::npos ? text_.size() : end + 1;
    return true;
  }

 private:
  std::string_view text_;
  size_t pos_ = 0;
};

bool is_space(char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; }
bool is_digit(char c) { return c >= '0' && c <= '9'; }

/// The next number of a line with std::from_chars, only where `istream >> value` would read the
/// same characters: then both give the correctly rounded value, i.e. the same one. Anything
/// else (a '+' sign, inf or nan, an exponent without digits, out of range, no number) returns
/// false, and the caller reads the line the slow way, with the stream's own result and errors.
template <typename T>
bool fast_number(std::string_view line, size_t& pos, T& value) {
  while (pos < line.size() && is_space(line[pos])) ++pos;
  if (pos >= line.size()) return false;
  const char* first = line.data() + pos;
  const char* last = line.data() + line.size();
  const char* digits = *first == '-' ? first + 1 : first;
  if (digits == last) return false;
  if constexpr (std::is_floating_point_v<T>) {
    if (!is_digit(*digits) && *digits != '.') return false;
  } else {
    if (!is_digit(*digits)) return false;
  }
  std::from_chars_result r{};
  if constexpr (std::is_floating_point_v<T>)
    r = std::from_chars(first, last, value, std::chars_format::general);
  else
    r = std::from_chars(first, last, value);
  if (r.ec != std::errc()) return false;
  if constexpr (std::is_floating_point_v<T>) {
    // The stream would also take an 'e' whose exponent from_chars refused, and then fail.
    if (r.ptr != last && (*r.ptr == 'e' || *r.ptr == 'E')) return false;
    if (!std::isfinite(value)) return false;
  }
  pos = static_cast<size_t>(r.ptr - line.data());
  return true;
}

/// OFF, read line by line so that per-face colours after the indices are ignored. The vertex
/// and face lines are parsed with from_chars (a stream per line cost about 7 us a line: 11 s
/// for a 1.6M-vertex file); a line it does not take is read with a stream as before, so values
/// and error messages are those of the stream.
PolygonSoup read_off_file(std::istream& in, const std::string& path, std::uintmax_t file_size) {
  const std::string text = read_all(in, file_size);
  LineReader lines(text);
  std::string_view view;
  int line_number = 0;
  auto next_content_view = [&](std::string_view& out) {
    while (lines.next(out)) {
      ++line_number;
      const auto hash = out.find('#');
      if (hash != std::string_view::npos) out = out.substr(0, hash);
      if (out.find_first_not_of(" \t\r\n") != std::string_view::npos) return true;
    }
    return false;
  };
  std::string line;
  auto next_content_line = [&](std::string& out) {
    if (!next_content_view(view)) return false;
    out.assign(view);
    return true;
  };
  auto where = [&]() { return "line " + std::to_string(line_number) + ": "; };
  if (!next_content_line(line)) fail(path, "empty file");
  std::istringstream header(line);
  std::string magic;
  header >> magic;
  if (magic != "OFF") fail(path, "not an OFF file (first token '" + magic + "', expected 'OFF')");
  long long nv = -1, nf = -1, ne = 0;
  if (!(header >> nv)) {
    if (!next_content_line(line)) fail(path, "missing the vertex/face counts");
    header.clear();
    header.str(line);
    header >> nv;
  }
  if (!(header >> nf) || nv < 0 || nf < 0) fail(path, where() + "bad vertex/face counts");
  header >> ne;
  // A vertex line is at least "0 0 0\n" (6 bytes), a face line "3 0 1 2\n" (8); the last line
  // may lack its newline, hence one byte of slack.
  const std::uintmax_t unknown = std::numeric_limits<std::uintmax_t>::max();
  const std::uintmax_t room = file_size == unknown ? file_size : file_size + 1;
  check_claimed_count(path, nv, "vertices", 6, room, file_size);
  check_claimed_count(path, nf, "faces", 8, room, file_size);
  PolygonSoup soup;
  soup.xyz.resize(3 * nv);
  for (long long i = 0; i < nv; ++i) {
    if (!next_content_view(view))
      fail(path, "unexpected end of file after " + std::to_string(i) + " of " +
                     std::to_string(nv) + " vertices");
    size_t pos = 0;
    double* xyz = &soup.xyz[3 * i];
    if (fast_number(view, pos, xyz[0]) && fast_number(view, pos, xyz[1]) &&
        fast_number(view, pos, xyz[2]))
      continue;
    std::istringstream s{std::string(view)};
    if (!(s >> xyz[0] >> xyz[1] >> xyz[2]))
      fail(path, where() + "vertex " + std::to_string(i) + " needs three numbers");
  }
  soup.polygons.resize(nf);
  for (long long f = 0; f < nf; ++f) {
    if (!next_content_view(view))
      fail(path, "unexpected end of file after " + std::to_string(f) + " of " +
                     std::to_string(nf) + " faces");
    auto& polygon = soup.polygons[f];
    size_t pos = 0;
    long long n = 0;
    if (fast_number(view, pos, n) && n >= 3 && n <= static_cast<long long>(view.size()) / 2) {
      polygon.resize(n);
      long long k = 0;
      while (k < n && fast_number(view, pos, polygon[k])) ++k;
      if (k == n) continue;
    }
    std::istringstream s{std::string(view)};
    if (!(s >> n)) fail(path, where() + "face " + std::to_string(f) + " has no vertex count");
    if (n < 3)
      fail(path, where() + "face " + std::to_string(f) + " has " + std::to_string(n) +
                     " vertices (at least 3 needed)");
    // Each index takes at least 2 characters: a larger count cannot be on this line.
    if (n > static_cast<long long>(view.size()) / 2)
      fail(path, where() + "face " + std::to_string(f) + " claims " + std::to_string(n) +
                     " vertices, more than its line of " + std::to_string(view.size()) +
                     " characters can hold");
    polygon.resize(n);
    for (long long k = 0; k < n; ++k)
      if (!(s >> polygon[k]))
        fail(path, where() + "face " + std::to_string(f) + " lists fewer than " +
                       std::to_string(n) + " integer vertex indices");
  }
  return soup;
}

PolygonSoup read_obj_file(std::istream& in, const std::string& path) {
  PolygonSoup soup;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.size() < 2) continue;
    auto where = [&]() { return "line " + std::to_string(line_number) + ": "; };
    if (line[0] == 'v' && (line[1] == ' ' || line[1] == '\t')) {
      std::istringstream s(line.substr(2));
      double x, y, z;
      if (!(s >> x >> y >> z)) fail(path, where() + "a vertex needs three numbers");
      soup.xyz.insert(soup.xyz.end(), {x, y, z});
    } else if (line[0] == 'f' && (line[1] == ' ' || line[1] == '\t')) {
      std::istringstream s(line.substr(2));
      std::string corner;
      std::vector<long long> polygon;
      const long long vertices_so_far = static_cast<long long>(soup.xyz.size() / 3);
      while (s >> corner) {
        // "i", "i/t", "i//n", "i/t/n"; negative indices count back from the last vertex.
        const std::string index_text = corner.substr(0, corner.find('/'));
        long long index = 0;
        try {
          size_t used = 0;
          index = std::stoll(index_text, &used);
          if (used != index_text.size()) throw std::invalid_argument("trailing text");
        } catch (const std::exception&) {
          fail(path, where() + "'" + corner + "' is not a face corner");
        }
        if (index == 0) fail(path, where() + "OBJ vertex indices start at 1, found 0");
        polygon.push_back(index > 0 ? index - 1 : vertices_so_far + index);
      }
      if (polygon.size() < 3)
        fail(path, where() + "a face needs at least 3 vertices, found " +
                       std::to_string(polygon.size()));
      soup.polygons.push_back(std::move(polygon));
    }
  }
  return soup;
}

// ---- PLY -------------------------------------------------------------------------------

enum class PlyFormat { Ascii, BinaryLittleEndian, BinaryBigEndian };

struct PlyProperty {
  std::string name;
  std::string type;        // scalar type, or the item type for a list
  std::string count_type;  // non-empty for a list
};

struct PlyElement {
  std::string name;
  long long count = 0;
  std::vector<PlyProperty> properties;
};

int ply_type_size(const std::string& type, const std::string& path) {
  if (type == "char" || type == "uchar" || type == "int8" || type == "uint8") return 1;
  if (type == "short" || type == "ushort" || type == "int16" || type == "uint16") return 2;
  if (type == "int" || type == "uint" || type == "int32" || type == "uint32" ||
      type == "float" || type == "float32")
    return 4;
  if (type == "double" || type == "float64") return 8;
  fail(path, "unknown PLY property type '" + type + "'");
}

class PlyValueReader {
 public:
  PlyValueReader(std::istream& in, PlyFormat format, const std::string& path)
      : in_(in), format_(format), path_(path) {}

  double read(const std::string& type) {
    if (format_ == PlyFormat::Ascii) {
      double value;
      if (!(in_ >> value)) fail(path_, "PLY body ends early or holds a non-number");
      return value;
    }
    const int size = ply_type_size(type, path_);
    unsigned char bytes[8];
    if (!in_.read(reinterpret_cast<char*>(bytes), size)) fail(path_, "PLY body ends early");
    if (format_ == PlyFormat::BinaryBigEndian) std::reverse(bytes, bytes + size);
    auto as = [&](auto value) {
      std::memcpy(&value, bytes, sizeof(value));
      return static_cast<double>(value);
    };
    if (type == "char" || type == "int8") return as(std::int8_t{});
    if (type == "uchar" || type == "uint8") return as(std::uint8_t{});
    if (type == "short" || type == "int16") return as(std::int16_t{});
    if (type == "ushort" || type == "uint16") return as(std::uint16_t{});
    if (type == "int" || type == "int32") return as(std::int32_t{});
    if (type == "uint" || type == "uint32") return as(std::uint32_t{});
    if (type == "float" || type == "float32") return as(float{});
    return as(double{});
  }

  /// A list's item count: a whole number in [0, 2^31) (the count type may be a float, and a
  /// NaN or huge value must not reach an integer conversion).
  long long read_count(const std::string& type) {
    const double n = read(type);
    if (!(n >= 0.0 && n <= static_cast<double>(kMaxCount)) || n != std::floor(n))
      fail(path_, "PLY list count " + std::to_string(n) + " is not a count");
    return static_cast<long long>(n);
  }

  /// A vertex index: a whole number small enough to convert (the range is checked later).
  long long read_index(const std::string& type) {
    const double index = read(type);
    if (!(std::fabs(index) <= 9.0e15) || index != std::floor(index))
      fail(path_, "PLY vertex index " + std::to_string(index) + " is not an integer");
    return static_cast<long long>(index);
  }

 private:
  std::istream& in_;
  PlyFormat format_;
  const std::string& path_;
};

/// Fewest bytes one item of `element` takes in the body: the fixed sizes (binary) or 2 bytes
/// per value (ASCII: a digit and a separator), a list counted with no item except a face's
/// vertex list, which has at least 3.
long long min_element_bytes(const PlyElement& element, PlyFormat format, const std::string& path) {
  long long bytes = 0;
  for (const auto& property : element.properties) {
    const auto size = [&](const std::string& type) {
      return format == PlyFormat::Ascii ? 2 : ply_type_size(type, path);
    };
    if (property.count_type.empty()) {
      bytes += size(property.type);
    } else {
      bytes += size(property.count_type);
      if (element.name == "face" &&
          (property.name == "vertex_indices" || property.name == "vertex_index"))
        bytes += 3 * size(property.type);
    }
  }
  return bytes;
}

PolygonSoup read_ply_file(std::istream& in, const std::string& path, std::uintmax_t file_size) {
  std::string line;
  if (!std::getline(in, line) || line.rfind("ply", 0) != 0)
    fail(path, "not a PLY file (it does not start with 'ply')");
  PlyFormat format = PlyFormat::Ascii;
  bool have_format = false;
  std::vector<PlyElement> elements;
  while (true) {
    if (!std::getline(in, line)) fail(path, "PLY header has no end_header");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream s(line);
    std::string keyword;
    s >> keyword;
    if (keyword == "end_header") break;
    if (keyword == "format") {
      std::string name;
      s >> name;
      if (name == "ascii") format = PlyFormat::Ascii;
      else if (name == "binary_little_endian") format = PlyFormat::BinaryLittleEndian;
      else if (name == "binary_big_endian") format = PlyFormat::BinaryBigEndian;
      else fail(path, "unknown PLY format '" + name + "'");
      have_format = true;
    } else if (keyword == "element") {
      PlyElement element;
      if (!(s >> element.name >> element.count) || element.count < 0)
        fail(path, "bad PLY element line '" + line + "'");
      // A second vertex or face element would overwrite the first's vertices or extend its
      // polygons: refused rather than read as some other mesh.
      if ((element.name == "vertex" || element.name == "face") &&
          std::any_of(elements.begin(), elements.end(),
                      [&](const PlyElement& e) { return e.name == element.name; }))
        fail(path, "PLY header declares a second '" + element.name + "' element");
      elements.push_back(element);
    } else if (keyword == "property") {
      if (elements.empty()) fail(path, "PLY property before any element");
      PlyProperty property;
      std::string type;
      s >> type;
      if (type == "list") {
        s >> property.count_type >> property.type >> property.name;
        ply_type_size(property.count_type, path);
      } else {
        property.type = type;
        s >> property.name;
      }
      ply_type_size(property.type, path);
      elements.back().properties.push_back(property);
    }
    // comment / obj_info lines are ignored
  }
  if (!have_format) fail(path, "PLY header has no format line");
  // Every element's count against what the rest of the file can hold, before any allocation.
  const std::streamoff header_bytes = in.tellg();
  std::uintmax_t room = file_size;
  if (file_size != std::numeric_limits<std::uintmax_t>::max()) {
    room = header_bytes > 0 && static_cast<std::uintmax_t>(header_bytes) < file_size
               ? file_size - static_cast<std::uintmax_t>(header_bytes)
               : 0;
    if (format == PlyFormat::Ascii) ++room;  // the last value may lack its separator
  }
  for (const auto& element : elements) {
    const long long each = min_element_bytes(element, format, path);
    check_claimed_count(path, element.count, element.name + " elements", each, room, file_size);
    if (room != std::numeric_limits<std::uintmax_t>::max())
      room -= static_cast<std::uintmax_t>(element.count) * static_cast<std::uintmax_t>(each);
  }

  PolygonSoup soup;
  PlyValueReader values(in, format, path);
  bool have_vertices = false;
  for (const auto& element : elements) {
    if (element.name == "vertex") {
      int ix = -1, iy = -1, iz = -1;
      for (int p = 0; p < static_cast<int>(element.properties.size()); ++p) {
        const auto& name = element.properties[p].name;
        if (name == "x") ix = p;
        if (name == "y") iy = p;
        if (name == "z") iz = p;
      }
      if (ix < 0 || iy < 0 || iz < 0) fail(path, "PLY vertex element lacks x, y or z");
      soup.xyz.resize(3 * element.count);
      std::vector<double> row(element.properties.size());
      for (long long i = 0; i < element.count; ++i) {
        for (size_t p = 0; p < element.properties.size(); ++p) {
          const auto& property = element.properties[p];
          if (!property.count_type.empty()) {
            const long long n = values.read_count(property.count_type);
            for (long long k = 0; k < n; ++k) values.read(property.type);
            row[p] = 0.0;
          } else {
            row[p] = values.read(property.type);
          }
        }
        soup.xyz[3 * i] = row[ix];
        soup.xyz[3 * i + 1] = row[iy];
        soup.xyz[3 * i + 2] = row[iz];
      }
      have_vertices = true;
    } else if (element.name == "face") {
      int list = -1;
      for (int p = 0; p < static_cast<int>(element.properties.size()); ++p) {
        const auto& property = element.properties[p];
        if (!property.count_type.empty() &&
            (property.name == "vertex_indices" || property.name == "vertex_index"))
          list = p;
      }
      if (list < 0) fail(path, "PLY face element lacks a vertex_indices list");
      soup.polygons.resize(element.count);
      for (long long f = 0; f < element.count; ++f) {
        for (int p = 0; p < static_cast<int>(element.properties.size()); ++p) {
          const auto& property = element.properties[p];
          if (property.count_type.empty()) {
            values.read(property.type);
            continue;
          }
          const long long n = values.read_count(property.count_type);
          if (p == list && n < 3)
            fail(path, "PLY face " + std::to_string(f) + " has " + std::to_string(n) +
                           " vertices (at least 3 needed)");
          for (long long k = 0; k < n; ++k) {
            if (p == list)
              soup.polygons[f].push_back(values.read_index(property.type));
            else
              values.read(property.type);
          }
        }
      }
    } else if (!element.properties.empty()) {
      // Skip elements we do not use (edges, materials ...).
      for (long long i = 0; i < element.count; ++i)
        for (const auto& property : element.properties) {
          if (property.count_type.empty()) {
            values.read(property.type);
          } else {
            const long long n = values.read_count(property.count_type);
            for (long long k = 0; k < n; ++k) values.read(property.type);
          }
        }
    }
  }
  if (!have_vertices) fail(path, "PLY file has no vertex element");
  return soup;
}

LoadedMesh triangulate(const PolygonSoup& soup, const std::string& path) {
  LoadedMesh out;
  const long long nv = static_cast<long long>(soup.xyz.size() / 3);
  long long num_triangles = 0;
  for (const auto& polygon : soup.polygons)
    num_triangles += static_cast<long long>(polygon.size()) - 2;
  if (nv > kMaxCount || num_triangles > kMaxCount)
    fail(path, std::to_string(nv) + " vertices and " + std::to_string(num_triangles) +
                   " triangles, more than the limit of " + std::to_string(kMaxCount));
  out.V.resize(nv, 3);
  for (long long i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k) out.V(i, k) = soup.xyz[3 * i + k];
  out.F.resize(num_triangles, 3);
  out.face_source.resize(num_triangles);
  long long t = 0;
  for (size_t p = 0; p < soup.polygons.size(); ++p) {
    const auto& polygon = soup.polygons[p];
    for (const long long index : polygon)
      if (index < 0 || index >= nv)
        fail(path, "polygon " + std::to_string(p) + " has vertex index " +
                       std::to_string(index) + " out of range [0, " + std::to_string(nv) + ")");
    // Fan triangulation keeps the polygon's orientation; good enough for the convex quads and
    // n-gons of scanned or modelled meshes.
    for (size_t k = 1; k + 1 < polygon.size(); ++k, ++t) {
      out.F(t, 0) = static_cast<std::int32_t>(polygon[0]);
      out.F(t, 1) = static_cast<std::int32_t>(polygon[k]);
      out.F(t, 2) = static_cast<std::int32_t>(polygon[k + 1]);
      out.face_source(t) = static_cast<std::int32_t>(p);
    }
  }
  return out;
}

}  // namespace

LoadedMesh load_mesh_file(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext != "off" && ext != "obj" && ext != "ply")
    fail(path, "unknown mesh format '." + ext + "' (OFF, OBJ and PLY are read)");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open the file (missing or unreadable)");
  const std::uintmax_t file_size = file_size_of(path);
  PolygonSoup soup = ext == "off" ? read_off_file(in, path, file_size)
                     : ext == "obj" ? read_obj_file(in, path)
                                    : read_ply_file(in, path, file_size);
  return triangulate(soup, path);
}

}  // namespace meshseg
