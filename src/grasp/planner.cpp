#include "tograsp/grasp/planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include <spdlog/spdlog.h>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/geometry/sampling.hpp"

namespace tograsp::grasp {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using geometry::Pose;

namespace {

// Sample points along each capsule's axis, for penetration and contact tests.
struct AxisSample {
  Vector3d point;  // hand frame
  double radius;
  int capsule;
};

std::vector<AxisSample> axis_samples(const std::vector<hand::Capsule>& caps) {
  std::vector<AxisSample> out;
  for (std::size_t c = 0; c < caps.size(); ++c) {
    const double len = (caps[c].b - caps[c].a).norm();
    const int n = std::max(2, static_cast<int>(std::ceil(len / 0.006))) + 1;
    for (int i = 0; i < n; ++i) {
      out.push_back({caps[c].a + (caps[c].b - caps[c].a) * (static_cast<double>(i) / (n - 1)),
                     caps[c].radius, static_cast<int>(c)});
    }
  }
  return out;
}

Matrix3d exp_so3(const Vector3d& w) {
  const double angle = w.norm();
  return angle < 1e-12 ? Matrix3d::Identity()
                       : Matrix3d(Eigen::AngleAxisd(angle, w / angle).toRotationMatrix());
}

}  // namespace

constexpr double kOpposition = 1.0;

struct GraspPlanner::Impl {
  const geometry::Mesh& mesh;
  std::string id;
  const objects::Category& category;
  const PartRule& rule;
  const hand::HandModel& hand;
  const EigenGrasps& eg;
  PlannerOptions opt;
  geometry::DistanceField sdf;
  Eigen::AlignedBox3d box;
  Vector3d centre;
  double radius;
  geometry::SurfaceSamples starts;  // surface points the rule allows, to start the search
  Vector3d palm_centre;             // hand frame

  Impl(const geometry::Mesh& m, const std::string& object_id, const objects::Category& c,
       const PartRule& r, const hand::HandModel& h, const EigenGrasps& e, const PlannerOptions& o)
      : mesh(m),
        id(object_id),
        category(c),
        rule(r),
        hand(h),
        eg(e),
        opt(o),
        sdf(m),
        box(geometry::bounds(m)),
        centre(box.center()),
        radius(0.5 * box.sizes().norm()) {
    const bool restricts =
        std::find(rule.allowed.begin(), rule.allowed.end(), false) != rule.allowed.end();
    if (restricts && !mesh.has_parts()) {
      throw core::InputError(id, "part labels",
                             "a labelled object (the " + rule.name + " rule restricts parts)");
    }
    core::Rng rng(core::stable_hash(id));
    const auto all = geometry::sample_surface(mesh, 4000, rng);
    for (std::size_t i = 0; i < all.points.size(); ++i) {
      if (!part_allowed(all.faces[i], all.points[i])) continue;
      starts.points.push_back(all.points[i]);
      starts.normals.push_back(all.normals[i]);
      starts.faces.push_back(all.faces[i]);
    }
    if (starts.points.empty()) {
      throw core::InputError(id, rule.name + " rule", "some surface on the parts the rule allows");
    }
    palm_centre = hand.pose(hand::Beta::Zero()).pads[1].point;
  }

  int part_of(int face) const { return mesh.has_parts() && face >= 0 ? mesh.face_parts[face] : -1; }

  bool part_allowed(int face, const Vector3d& p) const {
    if (!mesh.has_parts()) {
      return rule.region_axis < 0 || rule.allows(0, p, box.min(), box.max());
    }
    return rule.allows(part_of(face), p, box.min(), box.max());
  }

  // Contact energy (GraspIt's, with our weights): every virtual contact should lie on the
  // surface (distance in cm) facing it (1 - cos of the angle to the inward normal); plus
  // penetration (per mm, per axis sample), part-rule and approach penalties.
  double energy(const Pose& t, const hand::Beta& beta) const {
    const hand::HandGeometry posed = hand.pose(beta);
    const auto& pads = posed.pads;
    double e = 0;
    for (const auto& pad : pads) {
      const Vector3d q = t * pad.point;
      Vector3d g;
      const double d = sdf.distance(q, &g);
      const double facing = -(t.linear() * pad.normal).dot(g.normalized());
      e += std::min(std::abs(d), 0.1) / 0.01 + (1 - std::max(0.0, facing));
      if (std::abs(d) < 0.015 && !part_allowed(sdf.nearest_face(q), q)) e += 3.0;
    }
    e /= static_cast<double>(pads.size());
    // Opposition (ours, not GraspIt's): the thumb's distal pad should face the fingers' distal
    // pads, without which a hand cupped on one side of an object never holds it.
    Vector3d fingers = Vector3d::Zero();
    for (int f = 1; f < 5; ++f) fingers += pads[3 + 3 * f + 2].normal;
    e += kOpposition * (1 + pads[3 + 2].normal.dot(fingers.normalized()));
    for (const auto& s : axis_samples(posed.capsules)) {
      const double pen = s.radius - sdf.distance(t * s.point);
      if (pen > 0) e += 10.0 * pen / 0.001;
    }
    if (rule.approach) {
      const double angle = std::acos(std::clamp(t.linear().col(2).dot(*rule.approach), -1.0, 1.0));
      e += 5.0 * std::max(0.0, angle - rule.approach_within);
    }
    return e;
  }

  Pose start_pose(core::Rng& rng) const {
    const int n = static_cast<int>(starts.points.size());
    int pick = rng.uniform_int(0, n - 1);
    for (int tries = 0; rule.approach && tries < 50; ++tries) {
      if (rule.allows_approach(-starts.normals[pick])) break;
      pick = rng.uniform_int(0, n - 1);
    }
    const Vector3d x = starts.points[pick], nrm = starts.normals[pick];
    Matrix3d r;
    r.col(2) = -nrm;
    const Vector3d u = r.col(2).unitOrthogonal(), v = r.col(2).cross(u);
    const double roll = rng.uniform(0, 2 * M_PI);
    r.col(0) = std::cos(roll) * u + std::sin(roll) * v;
    r.col(1) = r.col(2).cross(r.col(0));
    const double offset = rng.uniform(0.005, 0.03);
    return geometry::make_pose(r, x + nrm * offset - r * palm_centre);
  }

  // Move the hand along its approach direction (palm normal) until some link touches, at most
  // 3 cm (GraspIt's approach-to-contact before the auto-grasp).
  Pose approach(Pose t, const hand::Beta& beta) const {
    const auto samples = axis_samples(hand.pose(beta).capsules);
    auto gap = [&](const Pose& p) {
      double g = std::numeric_limits<double>::infinity();
      for (const auto& s : samples) g = std::min(g, sdf.distance(p * s.point) - s.radius);
      return g;
    };
    for (int i = 0; i < 30 && gap(t) > 0.0005; ++i) {
      Pose next = t;
      next.translation() += t.linear().col(2) * 0.001;
      if (gap(next) < -0.0005) break;
      t = next;
    }
    return t;
  }

  // Flex each finger until its links touch (GraspIt's auto-grasp): a touching link stops the
  // joints proximal to it; distal joints keep closing.
  hand::Beta close_fingers(const Pose& t, hand::Beta beta) const {
    static const int kChains[5][3] = {
        {0, 3, 4}, {5, 7, 8}, {9, 11, 12}, {13, 15, 16}, {17, 19, 20}};
    const double step = M_PI / 180;
    for (int f = 0; f < 5; ++f) {
      bool active[3] = {true, true, true};
      for (int it = 0; it < 150; ++it) {
        hand::Beta next = beta;
        bool moved = false;
        for (int k = 0; k < 3; ++k) {
          if (!active[k]) continue;
          const int j = kChains[f][k];
          next[j] = std::min(beta[j] + step, hand::joints()[j].upper);
          moved = moved || next[j] > beta[j];
        }
        if (!moved) break;
        const auto caps = hand.pose(next).capsules;
        bool deep = false;
        for (int k = 0; k < 3; ++k) {
          const hand::Capsule& c = caps[caps.size() - 15 + 3 * f + k];
          double gap = std::numeric_limits<double>::infinity();
          for (const auto& s : axis_samples({c}))
            gap = std::min(gap, sdf.distance(t * s.point) - s.radius);
          if (gap <= 0.0005) {
            for (int m = 0; m <= k; ++m) active[m] = false;
            deep = deep || gap < -opt.max_penetration;
          }
        }
        if (!deep) beta = next;
        if (deep || !(active[0] || active[1] || active[2])) break;
      }
    }
    return beta;
  }

  std::vector<Contact> contacts(const Pose& t, const hand::Beta& beta, double* penetration) const {
    const auto caps = hand.pose(beta).capsules;
    std::vector<double> best(caps.size(), std::numeric_limits<double>::infinity());
    std::vector<Vector3d> at(caps.size());
    double pen = 0;
    for (const auto& s : axis_samples(caps)) {
      const Vector3d q = t * s.point;
      const double gap = sdf.distance(q) - s.radius;
      pen = std::max(pen, -gap);
      if (gap < best[s.capsule]) best[s.capsule] = gap, at[s.capsule] = q;
    }
    if (penetration) *penetration = pen;
    std::vector<Contact> out;
    for (std::size_t c = 0; c < caps.size(); ++c) {
      if (best[c] > opt.contact_distance) continue;
      Vector3d g;
      const double d = sdf.distance(at[c], &g);
      if (g.norm() < 1e-9) continue;
      Contact k;
      k.normal = g.normalized();
      k.point = at[c] - d * k.normal;
      k.link = caps[c].link;
      k.part = part_of(sdf.nearest_face(k.point));
      out.push_back(k);
    }
    return out;
  }

  bool obeys_rule(const Pose& t, const std::vector<Contact>& cs) const {
    if (!rule.allows_approach(t.linear().col(2))) return false;
    for (const auto& c : cs) {
      if (!part_allowed(sdf.nearest_face(c.point), c.point)) return false;
    }
    return true;
  }

  Quality quality(const std::vector<Contact>& cs) const {
    return grasp_quality(cs, centre, radius, opt.mu, opt.cone_edges);
  }

  // Simulated annealing from a random start; returns the lowest-energy state seen.
  std::pair<Pose, Eigen::VectorXd> anneal(core::Rng& rng, double* best_energy) const {
    Pose pose = start_pose(rng);
    Eigen::VectorXd a(eg.size());
    for (int i = 0; i < eg.size(); ++i) a[i] = rng.uniform(eg.lo[i], eg.hi[i]);
    double e = energy(pose, eg.posture(a));
    Pose best_pose = pose;
    Eigen::VectorXd best_a = a;
    *best_energy = e;
    for (int k = 0; k < opt.steps; ++k) {
      const double temp = opt.t0 * std::exp(-opt.cooling * std::pow(k, 1.0 / opt.dims));
      // Neighbourhoods shrink with the temperature, as in GraspIt's.
      const double scale = std::max(0.03, std::pow(temp / opt.t0, 1.0 / opt.dims));
      Pose cand = pose;
      cand.linear() = exp_so3(Vector3d(rng.normal(), rng.normal(), rng.normal()) * 0.25 * scale) *
                      pose.linear();
      cand.translation() += Vector3d(rng.normal(), rng.normal(), rng.normal()) * 0.02 * scale;
      Eigen::VectorXd ca = a;
      for (int i = 0; i < eg.size(); ++i) {
        ca[i] = std::clamp(a[i] + rng.normal() * 0.3 * scale * (eg.hi[i] - eg.lo[i]), eg.lo[i],
                           eg.hi[i]);
      }
      const double ce = energy(cand, eg.posture(ca));
      if (ce < e || rng.uniform() < std::exp((e - ce) / temp)) {
        pose = cand, a = ca, e = ce;
        if (e < *best_energy) *best_energy = e, best_pose = pose, best_a = a;
      }
    }
    return {best_pose, best_a};
  }
};

GraspPlanner::GraspPlanner(const geometry::Mesh& object, const std::string& object_id,
                           const objects::Category& category, const PartRule& rule,
                           const hand::HandModel& hand, const EigenGrasps& eigengrasps,
                           const PlannerOptions& options)
    : impl_(std::make_unique<Impl>(object, object_id, category, rule, hand, eigengrasps, options)) {
}

GraspPlanner::~GraspPlanner() = default;

std::vector<Contact> GraspPlanner::contacts(const Pose& t, const hand::Beta& beta,
                                            double* penetration) const {
  return impl_->contacts(t, beta, penetration);
}

bool GraspPlanner::obeys_rule(const Pose& t, const std::vector<Contact>& cs) const {
  return impl_->obeys_rule(t, cs);
}

Quality GraspPlanner::quality(const std::vector<Contact>& cs) const {
  return impl_->quality(cs);
}

std::vector<HumanGrasp> GraspPlanner::plan(core::Rng& rng, PlanStats* stats) const {
  const Impl& m = *impl_;
  PlanStats local;
  PlanStats& st = stats ? *stats : local;
  std::vector<HumanGrasp> kept;
  for (int attempt = 0;
       attempt < m.opt.max_attempts && static_cast<int>(kept.size()) < m.opt.per_object;
       ++attempt) {
    ++st.attempts;
    double e = 0;
    const auto [annealed, a] = m.anneal(rng, &e);
    const Pose pose = m.approach(annealed, m.eg.posture(a));
    const hand::Beta beta = m.close_fingers(pose, m.eg.posture(a));
    double pen = 0;
    const auto cs = m.contacts(pose, beta, &pen);
    if (static_cast<int>(cs.size()) < m.opt.min_contacts) {
      ++st.few_contacts;
      continue;
    }
    if (pen > m.opt.max_penetration) {
      ++st.penetrating;
      continue;
    }
    if (!m.obeys_rule(pose, cs)) {
      ++st.rule;
      continue;
    }
    const Quality q = m.quality(cs);
    if (!q.force_closure) {
      ++st.no_closure;
      if (spdlog::should_log(spdlog::level::trace)) {
        std::string links;
        for (const auto& c : cs) links += " " + hand::link_names()[c.link];
        spdlog::trace("{} attempt {}: no force closure, energy {:.2f}, contacts:{}", m.id, attempt,
                      e, links);
      }
      continue;
    }
    const bool similar = std::any_of(kept.begin(), kept.end(), [&](const HumanGrasp& g) {
      return (g.T_object_hand.translation() - pose.translation()).norm() <
                 m.opt.min_wrist_distance &&
             geometry::rotation_angle_between(g.T_object_hand.linear(), pose.linear()) <
                 m.opt.min_wrist_angle;
    });
    if (similar) {
      ++st.similar;
      continue;
    }
    HumanGrasp g;
    g.T_object_hand = pose;
    g.beta = beta;
    g.contacts = cs;
    g.epsilon = q.epsilon;
    g.volume = q.volume;
    g.energy = e;
    g.penetration = pen;
    g.attempt = attempt;
    kept.push_back(g);
    ++st.accepted;
  }
  return kept;
}

}  // namespace tograsp::grasp
