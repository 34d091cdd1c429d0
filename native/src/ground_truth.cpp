#include "meshseg/ground_truth.h"

#include "meshseg/errors.h"

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

namespace meshseg {
namespace {

/// Checks that every labeling has `expected` entries; `what` names the element ("face" or
/// "vertex") so the message says which count is off.
void validate_labelings(const std::vector<VectorXi>& labelings, Eigen::Index expected,
                        const char* what) {
  if (labelings.empty())
    throw InvalidInput(std::string("no labelings given: need at least one ") + what +
                       " labeling to compute a boundary probability");
  for (std::size_t k = 0; k < labelings.size(); ++k)
    if (labelings[k].size() != expected) {
      std::ostringstream s;
      s << what << " labeling " << k << " has " << labelings[k].size()
        << " labels, but the mesh has " << expected << " " << what << "s (one label per " << what
        << " is required)";
      throw InvalidInput(s.str());
    }
}

std::string trim(const std::string& line) {
  const char* ws = " \t\r\n\f\v";
  const auto first = line.find_first_not_of(ws);
  if (first == std::string::npos) return {};
  const auto last = line.find_last_not_of(ws);
  return line.substr(first, last - first + 1);
}

}  // namespace

VectorXd edge_boundary_probability(const Mesh& mesh, const std::vector<VectorXi>& face_labelings) {
  validate_labelings(face_labelings, mesh.num_faces(), "face");
  const int ne = mesh.num_edges();
  // Count per edge first and divide once, so p is exactly (count / K) whatever K is.
  Eigen::VectorXi count = Eigen::VectorXi::Zero(ne);
  for (int e = 0; e < ne; ++e) {
    const auto [f0, f1] = mesh.edge_faces(e);
    if (f1 < 0) continue;  // an open-mesh boundary edge separates no two faces
    for (const VectorXi& labels : face_labelings)
      if (labels(f0) != labels(f1)) ++count(e);
  }
  return count.cast<double>() / static_cast<double>(face_labelings.size());
}

VectorXd edge_boundary_probability_from_vertex_labels(
    const Mesh& mesh, const std::vector<VectorXi>& vertex_labelings) {
  validate_labelings(vertex_labelings, mesh.num_vertices(), "vertex");
  const MatrixX2i& E = mesh.edges();
  const int ne = mesh.num_edges();
  Eigen::VectorXi count = Eigen::VectorXi::Zero(ne);
  for (int e = 0; e < ne; ++e)
    for (const VectorXi& labels : vertex_labelings)
      if (labels(E(e, 0)) != labels(E(e, 1))) ++count(e);
  return count.cast<double>() / static_cast<double>(vertex_labelings.size());
}

VectorXi read_label_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InvalidInput("cannot open label file '" + path + "'");
  std::vector<std::int32_t> labels;
  std::string line;
  long line_number = 0;
  long first_empty_line = 0;  // 0 = none seen yet
  while (std::getline(in, line)) {
    ++line_number;
    const std::string text = trim(line);
    if (text.empty()) {
      if (first_empty_line == 0) first_empty_line = line_number;
      continue;
    }
    if (first_empty_line != 0) {
      std::ostringstream s;
      s << "label file '" << path << "': line " << first_empty_line
        << " is empty but a label follows on line " << line_number
        << " (one integer per line, empty lines only at the end)";
      throw InvalidInput(s.str());
    }
    // strtol rather than streams: it tells us exactly where the number ends, so "3x" or "1.5"
    // is refused instead of read as 3 or 1.
    errno = 0;
    char* end = nullptr;
    const long value = std::strtol(text.c_str(), &end, 10);
    const bool parsed = end != text.c_str() && *end == '\0';
    if (!parsed || errno == ERANGE || value < std::numeric_limits<std::int32_t>::min() ||
        value > std::numeric_limits<std::int32_t>::max()) {
      std::ostringstream s;
      s << "label file '" << path << "': line " << line_number << " is not an integer label: '"
        << text << "'";
      throw InvalidInput(s.str());
    }
    labels.push_back(static_cast<std::int32_t>(value));
  }
  if (in.bad()) throw InvalidInput("label file '" + path + "': read error");
  return Eigen::Map<const VectorXi>(labels.data(), static_cast<Eigen::Index>(labels.size()));
}

VectorXi read_face_labels(const std::string& path, int expected_count) {
  if (expected_count < 0) {
    std::ostringstream s;
    s << "read_face_labels: expected_count must be >= 0, got " << expected_count;
    throw InvalidInput(s.str());
  }
  VectorXi labels = read_label_file(path);
  if (labels.size() != expected_count) {
    std::ostringstream s;
    s << "label file '" << path << "' has " << labels.size() << " labels, expected "
      << expected_count << " (one per face)";
    throw InvalidInput(s.str());
  }
  return labels;
}

}  // namespace meshseg
