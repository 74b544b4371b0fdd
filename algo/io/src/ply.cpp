// Binary PLY writer and a tolerant PLY reader (binary little-endian or ASCII).
#include "rgbdflow/io/ply.hpp"

#include "rgbdflow/io/atomic_file.hpp"

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace rgbdflow::io {
namespace {

static_assert(std::endian::native == std::endian::little, "the PLY writer assumes a little-endian host");

template <class T>
void put(std::string& buf, T v) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &v, sizeof(T));
  buf.append(bytes, sizeof(T));
}

IoResult write_file(const std::string& path, const std::string& header, const std::string& body) {
  return write_file_atomic(path, [&](std::ostream& out) {
    out.write(header.data(), static_cast<std::streamsize>(header.size()));
    out.write(body.data(), static_cast<std::streamsize>(body.size()));
  });
}

std::string vertex_header(std::size_t n, bool normals, bool colors) {
  std::ostringstream h;
  h << "element vertex " << n << "\n"
    << "property float x\nproperty float y\nproperty float z\n";
  if (normals) h << "property float nx\nproperty float ny\nproperty float nz\n";
  if (colors) h << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  return h.str();
}

// --- reader --------------------------------------------------------------------

enum class Scalar { kI8, kU8, kI16, kU16, kI32, kU32, kF32, kF64, kInvalid };

Scalar parse_scalar(const std::string& s) {
  if (s == "char" || s == "int8") return Scalar::kI8;
  if (s == "uchar" || s == "uint8") return Scalar::kU8;
  if (s == "short" || s == "int16") return Scalar::kI16;
  if (s == "ushort" || s == "uint16") return Scalar::kU16;
  if (s == "int" || s == "int32") return Scalar::kI32;
  if (s == "uint" || s == "uint32") return Scalar::kU32;
  if (s == "float" || s == "float32") return Scalar::kF32;
  if (s == "double" || s == "float64") return Scalar::kF64;
  return Scalar::kInvalid;
}

std::size_t scalar_size(Scalar s) {
  switch (s) {
    case Scalar::kI8:
    case Scalar::kU8:
      return 1;
    case Scalar::kI16:
    case Scalar::kU16:
      return 2;
    case Scalar::kI32:
    case Scalar::kU32:
    case Scalar::kF32:
      return 4;
    case Scalar::kF64:
      return 8;
    default:
      return 0;
  }
}

struct Property {
  std::string name;
  Scalar type = Scalar::kF32;
  bool is_list = false;
  Scalar count_type = Scalar::kU8;
};

struct Element {
  std::string name;
  std::size_t count = 0;
  std::vector<Property> props;
};

// Reads scalars from a binary buffer or ASCII tokens.
class Source {
 public:
  Source(const std::string& data, std::size_t pos, bool ascii) : data_(data), pos_(pos), ascii_(ascii) {
    if (ascii_) text_.str(data_.substr(pos_));
  }
  bool read(Scalar t, double& v) {
    if (ascii_) {
      if (!(text_ >> v)) return false;
      // An ASCII value must fit its declared type (binary values do by construction).
      out_of_range_ = !fits(t, v);
      return !out_of_range_;
    }
    const std::size_t n = scalar_size(t);
    if (pos_ + n > data_.size()) return false;
    const char* p = data_.data() + pos_;
    pos_ += n;
    switch (t) {
      case Scalar::kI8:
        v = static_cast<double>(static_cast<std::int8_t>(*p));
        break;
      case Scalar::kU8:
        v = static_cast<double>(static_cast<std::uint8_t>(*p));
        break;
      case Scalar::kI16:
        v = get<std::int16_t>(p);
        break;
      case Scalar::kU16:
        v = get<std::uint16_t>(p);
        break;
      case Scalar::kI32:
        v = get<std::int32_t>(p);
        break;
      case Scalar::kU32:
        v = get<std::uint32_t>(p);
        break;
      case Scalar::kF32:
        v = get<float>(p);
        break;
      case Scalar::kF64:
        v = get<double>(p);
        break;
      default:
        return false;
    }
    return true;
  }

  /// The last read failed because an ASCII value did not fit its type.
  [[nodiscard]] bool out_of_range() const { return out_of_range_; }

 private:
  static bool fits(Scalar t, double v) {
    auto in = [v](double lo, double hi) { return v >= lo && v <= hi && v == std::floor(v); };
    switch (t) {
      case Scalar::kI8:
        return in(-128, 127);
      case Scalar::kU8:
        return in(0, 255);
      case Scalar::kI16:
        return in(-32768, 32767);
      case Scalar::kU16:
        return in(0, 65535);
      case Scalar::kI32:
        return in(-2147483648.0, 2147483647.0);
      case Scalar::kU32:
        return in(0, 4294967295.0);
      case Scalar::kF32:
        return !std::isfinite(v) || std::abs(v) <= std::numeric_limits<float>::max();
      default:
        return true;
    }
  }
  bool out_of_range_ = false;
  template <class T>
  static double get(const char* p) {
    T x;
    std::memcpy(&x, p, sizeof(T));
    return static_cast<double>(x);
  }
  const std::string& data_;
  std::size_t pos_;
  bool ascii_;
  std::istringstream text_;
};

}  // namespace

IoResult write_ply(const std::string& path, const PointCloud& cloud) {
  const std::size_t n = cloud.points.size();
  const bool normals = !cloud.normals.empty();
  const bool colors = !cloud.colors.empty();
  if ((normals && cloud.normals.size() != n) || (colors && cloud.colors.size() != n))
    return IoResult::failure(where(path, 0, "point cloud normals/colours do not match its points"));
  std::string header = "ply\nformat binary_little_endian 1.0\ncomment rgbdflow point cloud, frame " +
                       cloud.frame + "\n" + vertex_header(n, normals, colors) + "end_header\n";
  std::string body;
  body.reserve(n * (12 + (normals ? 12 : 0) + (colors ? 3 : 0)));
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) put<float>(body, cloud.points[i][k]);
    if (normals)
      for (int k = 0; k < 3; ++k) put<float>(body, cloud.normals[i][k]);
    if (colors)
      for (int k = 0; k < 3; ++k) put<std::uint8_t>(body, cloud.colors[i][k]);
  }
  return write_file(path, header, body);
}

IoResult write_ply(const std::string& path, const TriangleMesh& mesh) {
  const std::size_t n = mesh.vertices.size();
  const bool colors = !mesh.colors.empty();
  if (colors && mesh.colors.size() != n)
    return IoResult::failure(where(path, 0, "mesh colours do not match its vertices"));
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k)
      if (t[k] < 0 || static_cast<std::size_t>(t[k]) >= n)
        return IoResult::failure(where(path, 0, "mesh triangle index out of range"));
  // Vertex normals: the area-weighted mean of the adjacent faces' normals (the cross
  // product of two edges has twice the face's area as its length), so viewers shade
  // exactly the surface drawn, oriented by the winding (counter-clockwise seen from the
  // front). A vertex of no triangle gets (0, 0, 0).
  std::vector<Eigen::Vector3f> normals(n, Eigen::Vector3f::Zero());
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3f& a = mesh.vertices[static_cast<std::size_t>(t[0])];
    const Eigen::Vector3f face = (mesh.vertices[static_cast<std::size_t>(t[1])] - a)
                                     .cross(mesh.vertices[static_cast<std::size_t>(t[2])] - a);
    for (int k = 0; k < 3; ++k) normals[static_cast<std::size_t>(t[k])] += face;
  }
  for (auto& v : normals) {
    const float len = v.norm();
    v = len > 0 ? Eigen::Vector3f(v / len) : Eigen::Vector3f::Zero();
  }
  std::string header = "ply\nformat binary_little_endian 1.0\ncomment rgbdflow triangle mesh\n" +
                       vertex_header(n, true, colors) + "element face " +
                       std::to_string(mesh.triangles.size()) +
                       "\nproperty list uchar int vertex_indices\nend_header\n";
  std::string body;
  body.reserve(n * (24 + (colors ? 3 : 0)) + mesh.triangles.size() * 13);
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) put<float>(body, mesh.vertices[i][k]);
    for (int k = 0; k < 3; ++k) put<float>(body, normals[i][k]);
    if (colors)
      for (int k = 0; k < 3; ++k) put<std::uint8_t>(body, mesh.colors[i][k]);
  }
  for (const auto& t : mesh.triangles) {
    put<std::uint8_t>(body, 3);
    for (int k = 0; k < 3; ++k) put<std::int32_t>(body, t[k]);
  }
  return write_file(path, header, body);
}

PlyReadResult read_ply(const std::string& path) {
  PlyReadResult r;
  auto fail = [&](int line, const std::string& msg) {
    r.ok = false;
    r.error = where(path, line, msg);
    return r;
  };
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(0, std::filesystem::exists(path) ? "cannot open for reading" : "no such file");
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());

  // Header: ASCII lines up to "end_header".
  std::vector<Element> elements;
  bool ascii = false;
  std::size_t pos = 0;
  int line_no = 0;
  bool ended = false;
  while (pos < data.size()) {
    const std::size_t eol = data.find('\n', pos);
    if (eol == std::string::npos) break;
    std::string line = data.substr(pos, eol - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos = eol + 1;
    ++line_no;
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (line_no == 1) {
      if (word != "ply") return fail(1, "not a PLY file (missing 'ply' magic)");
      continue;
    }
    if (word == "format") {
      std::string fmt;
      ls >> fmt;
      if (fmt == "ascii")
        ascii = true;
      else if (fmt != "binary_little_endian")
        return fail(line_no, "unsupported PLY format '" + fmt + "'");
    } else if (word == "element") {
      Element e;
      long long count = -1;
      ls >> e.name >> count;
      if (!ls || count < 0) return fail(line_no, "malformed element line");
      e.count = static_cast<std::size_t>(count);
      // One vertex list and one face list: a second would give points without the
      // first one's normals or colours, and faces indexing an ambiguous list.
      if (e.name == "vertex" || e.name == "face")
        for (const Element& prev : elements)
          if (prev.name == e.name) return fail(line_no, "second '" + e.name + "' element");
      elements.push_back(e);
    } else if (word == "property") {
      if (elements.empty()) return fail(line_no, "property before any element");
      Property p;
      std::string t;
      ls >> t;
      if (t == "list") {
        std::string ct, it;
        ls >> ct >> it >> p.name;
        p.is_list = true;
        p.count_type = parse_scalar(ct);
        p.type = parse_scalar(it);
        if (p.count_type == Scalar::kInvalid) return fail(line_no, "unknown PLY type '" + ct + "'");
        if (p.type == Scalar::kInvalid) return fail(line_no, "unknown PLY type '" + it + "'");
      } else {
        ls >> p.name;
        p.type = parse_scalar(t);
        if (p.type == Scalar::kInvalid) return fail(line_no, "unknown PLY type '" + t + "'");
      }
      if (p.name.empty()) return fail(line_no, "malformed property line");
      elements.back().props.push_back(p);
    } else if (word == "end_header") {
      ended = true;
      break;
    } else if (word != "comment" && word != "obj_info" && !word.empty()) {
      return fail(line_no, "unexpected header keyword '" + word + "'");
    }
  }
  if (!ended) return fail(0, "truncated header (no end_header)");

  Source src(data, pos, ascii);
  auto bad_data = [&](const Element& e) {
    return fail(0, std::string(src.out_of_range() ? "value out of the range of its type" : "truncated data") +
                       " in element '" + e.name + "'");
  };
  for (const Element& e : elements) {
    const bool is_vertex = e.name == "vertex";
    const bool is_face = e.name == "face";
    int ix = -1, iy = -1, iz = -1, inx = -1, iny = -1, inz = -1, ir = -1, ig = -1, ib = -1, iface = -1;
    for (int k = 0; k < static_cast<int>(e.props.size()); ++k) {
      const std::string& n = e.props[k].name;
      if (n == "x")
        ix = k;
      else if (n == "y")
        iy = k;
      else if (n == "z")
        iz = k;
      else if (n == "nx")
        inx = k;
      else if (n == "ny")
        iny = k;
      else if (n == "nz")
        inz = k;
      else if (n == "red" || n == "r")
        ir = k;
      else if (n == "green" || n == "g")
        ig = k;
      else if (n == "blue" || n == "b")
        ib = k;
      else if ((n == "vertex_indices" || n == "vertex_index") && e.props[k].is_list)
        iface = k;
    }
    if (is_vertex && (ix < 0 || iy < 0 || iz < 0)) return fail(0, "vertex element without x, y, z");
    const bool normals = is_vertex && inx >= 0 && iny >= 0 && inz >= 0;
    const bool colors = is_vertex && ir >= 0 && ig >= 0 && ib >= 0;
    std::vector<double> vals(e.props.size());
    std::vector<int> poly;
    for (std::size_t i = 0; i < e.count; ++i) {
      poly.clear();
      for (int k = 0; k < static_cast<int>(e.props.size()); ++k) {
        const Property& p = e.props[k];
        if (!p.is_list) {
          if (!src.read(p.type, vals[k])) return bad_data(e);
          continue;
        }
        double cnt = 0;
        if (!src.read(p.count_type, cnt)) return bad_data(e);
        if (!(cnt >= 0 && cnt <= std::numeric_limits<int>::max()))
          return fail(0, "bad list length in element '" + e.name + "'");
        for (int j = 0; j < static_cast<int>(cnt); ++j) {
          double v = 0;
          if (!src.read(p.type, v)) return bad_data(e);
          if (k != iface) continue;
          if (!(v >= 0 && v <= std::numeric_limits<int>::max())) return fail(0, "face index out of range");
          poly.push_back(static_cast<int>(v));
        }
      }
      if (is_vertex) {
        // Conversions below are defined only in range: check first.
        constexpr double kFloatMax = std::numeric_limits<float>::max();
        for (int k : {ix, iy, iz, inx, iny, inz})
          if (k >= 0 && std::isfinite(vals[k]) && std::abs(vals[k]) > kFloatMax)
            return fail(0, "vertex " + std::to_string(i) + ": coordinate out of the float range");
        for (int k : {ir, ig, ib})
          if (colors && !(vals[k] >= 0 && vals[k] <= 255))
            return fail(0, "vertex " + std::to_string(i) + ": colour outside 0..255");
        Eigen::Vector3f pt(static_cast<float>(vals[ix]), static_cast<float>(vals[iy]),
                           static_cast<float>(vals[iz]));
        r.cloud.points.push_back(pt);
        r.mesh.vertices.push_back(pt);
        if (normals)
          r.cloud.normals.emplace_back(static_cast<float>(vals[inx]), static_cast<float>(vals[iny]),
                                       static_cast<float>(vals[inz]));
        if (colors) {
          std::array<std::uint8_t, 3> c{static_cast<std::uint8_t>(vals[ir]),
                                        static_cast<std::uint8_t>(vals[ig]),
                                        static_cast<std::uint8_t>(vals[ib])};
          r.cloud.colors.push_back(c);
          r.mesh.colors.push_back(c);
        }
      } else if (is_face && iface >= 0) {
        r.has_faces = true;
        for (std::size_t j = 2; j < poly.size(); ++j)
          r.mesh.triangles.emplace_back(poly[0], poly[j - 1], poly[j]);
      }
    }
  }
  const auto nv = static_cast<int>(r.mesh.vertices.size());
  for (const auto& t : r.mesh.triangles)
    if (t.minCoeff() < 0 || t.maxCoeff() >= nv) return fail(0, "face index out of range");
  return r;
}

void append_cloud(PointCloud& a, const PointCloud& c) {
  const std::size_t n_old = a.points.size();
  const bool normals = !a.normals.empty() || !c.normals.empty();
  const bool colors = !a.colors.empty() || !c.colors.empty();
  a.points.insert(a.points.end(), c.points.begin(), c.points.end());
  if (normals) {
    a.normals.resize(n_old, Eigen::Vector3f::Zero());
    if (c.normals.empty())
      a.normals.resize(a.points.size(), Eigen::Vector3f::Zero());
    else
      a.normals.insert(a.normals.end(), c.normals.begin(), c.normals.end());
  }
  if (colors) {
    a.colors.resize(n_old, {128, 128, 128});
    if (c.colors.empty())
      a.colors.resize(a.points.size(), {128, 128, 128});
    else
      a.colors.insert(a.colors.end(), c.colors.begin(), c.colors.end());
  }
}

}  // namespace rgbdflow::io
