#include "world/mesh_simplification.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

namespace ipsim::world {

TriangleMesh ClusterVertices(const TriangleMesh& mesh, double cell) {
  if (!(cell > 0.0) || !std::isfinite(cell))
    throw std::invalid_argument("mesh clustering: the cell must be positive and finite");
  // Per input vertex, its cell's index in the output, cells numbered in order of first use.
  std::map<std::array<long long, 3>, int> cell_index;
  std::vector<int> cluster(mesh.vertices.size(), -1);
  std::vector<Eigen::Vector3d> sum;
  std::vector<int> count;
  auto cluster_of = [&](int v) {
    if (cluster[v] >= 0) return cluster[v];
    const Eigen::Vector3d& p = mesh.vertices[v];
    const std::array<long long, 3> key{static_cast<long long>(std::floor(p.x() / cell)),
                                       static_cast<long long>(std::floor(p.y() / cell)),
                                       static_cast<long long>(std::floor(p.z() / cell))};
    auto [it, inserted] = cell_index.emplace(key, static_cast<int>(sum.size()));
    if (inserted) {
      sum.push_back(Eigen::Vector3d::Zero());
      count.push_back(0);
    }
    sum[it->second] += p;
    ++count[it->second];
    return cluster[v] = it->second;
  };
  TriangleMesh result;
  std::set<std::array<int, 3>> seen;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    if ((t.array() < 0).any() || (t.array() >= static_cast<int>(mesh.vertices.size())).any())
      throw std::invalid_argument("mesh clustering: a triangle's vertex index is out of range");
    const Eigen::Vector3i c(cluster_of(t[0]), cluster_of(t[1]), cluster_of(t[2]));
    if (c[0] == c[1] || c[1] == c[2] || c[0] == c[2]) continue;
    std::array<int, 3> key{c[0], c[1], c[2]};
    std::sort(key.begin(), key.end());
    if (!seen.insert(key).second) continue;
    result.triangles.push_back(c);
  }
  result.vertices.resize(sum.size());
  for (size_t k = 0; k < sum.size(); ++k) result.vertices[k] = sum[k] / count[k];
  // Drop the clusters no kept triangle uses, renumbering in order of first use.
  std::vector<int> renumber(sum.size(), -1);
  TriangleMesh compact;
  for (Eigen::Vector3i& t : result.triangles) {
    for (int k = 0; k < 3; ++k) {
      if (renumber[t[k]] < 0) {
        renumber[t[k]] = static_cast<int>(compact.vertices.size());
        compact.vertices.push_back(result.vertices[t[k]]);
      }
      t[k] = renumber[t[k]];
    }
    compact.triangles.push_back(t);
  }
  return compact;
}

}  // namespace ipsim::world
