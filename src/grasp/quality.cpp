#include "tograsp/grasp/quality.hpp"

#include <libqhullcpp/Qhull.h>
#include <libqhullcpp/QhullError.h>
#include <libqhullcpp/QhullFacet.h>
#include <libqhullcpp/QhullFacetList.h>
#include <libqhullcpp/QhullHyperplane.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace tograsp::grasp {

Quality grasp_quality(const std::vector<Contact>& contacts, const Eigen::Vector3d& centre,
                      double torque_scale, double mu, int edges, double torsion) {
  Quality q;
  if (contacts.size() < 2 || !(torque_scale > 0)) return q;
  std::vector<double> coords;
  for (const Contact& c : contacts) {
    const Eigen::Vector3d n = -c.normal.normalized();
    const Eigen::Vector3d t1 = n.unitOrthogonal(), t2 = n.cross(t1);
    for (int k = 0; k < edges; ++k) {
      const double a = 2 * M_PI * k / edges;
      const Eigen::Vector3d f = n + mu * (std::cos(a) * t1 + std::sin(a) * t2);
      const Eigen::Vector3d tau = (c.point - centre).cross(f) / torque_scale;
      coords.insert(coords.end(), {f.x(), f.y(), f.z(), tau.x(), tau.y(), tau.z()});
    }
    if (torsion > 0) {
      for (double sign : {-1.0, 1.0}) {
        const Eigen::Vector3d tau =
            ((c.point - centre).cross(n) + sign * mu * torsion * n) / torque_scale;
        coords.insert(coords.end(), {n.x(), n.y(), n.z(), tau.x(), tau.y(), tau.z()});
      }
    }
  }
  try {
    orgQhull::Qhull hull;
    std::ostringstream sink;
    hull.setOutputStream(&sink);
    hull.setErrorStream(&sink);
    hull.runQhull("", 6, static_cast<int>(coords.size() / 6), coords.data(), "Qt FA");
    double eps = std::numeric_limits<double>::infinity();
    for (const orgQhull::QhullFacet& f : hull.facetList()) {
      // Inside points satisfy normal . x + offset <= 0, so -offset is the origin's distance.
      eps = std::min(eps, -f.hyperplane().offset());
    }
    q.volume = hull.volume();
    q.force_closure = eps > 1e-9;
    q.epsilon = q.force_closure ? eps : 0.0;
  } catch (const orgQhull::QhullError&) {
    return Quality{};
  }
  return q;
}

}  // namespace tograsp::grasp
