#include "tograsp/objects/generators.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include "tograsp/core/error.hpp"

namespace tograsp::objects {

using Eigen::Vector3d;
using geometry::Mesh;
using Ring = std::vector<Vector3d>;

namespace {

// Joins rings (each with the same point count, ordered consistently around the loft axis)
// and closes both ends with a fan; labels each face with part(face centroid). Faces end up
// outward-facing whatever the ring direction (the enclosed volume is made positive).
Mesh loft(const std::vector<Ring>& rings, const std::vector<std::string>& part_names,
          const std::function<std::string(const Vector3d&)>& part) {
  Mesh m;
  const int k = static_cast<int>(rings.front().size());
  const int s = static_cast<int>(rings.size());
  for (const auto& r : rings) m.vertices.insert(m.vertices.end(), r.begin(), r.end());
  auto id = [k](int ring, int j) { return ring * k + (j % k); };
  for (int i = 0; i + 1 < s; ++i) {
    for (int j = 0; j < k; ++j) {
      m.faces.emplace_back(id(i, j), id(i, j + 1), id(i + 1, j + 1));
      m.faces.emplace_back(id(i, j), id(i + 1, j + 1), id(i + 1, j));
    }
  }
  auto centre = [](const Ring& r) {
    Vector3d c = Vector3d::Zero();
    for (const auto& p : r) c += p;
    return Vector3d(c / static_cast<double>(r.size()));
  };
  const int c0 = static_cast<int>(m.vertices.size());
  m.vertices.push_back(centre(rings.front()));
  const int c1 = static_cast<int>(m.vertices.size());
  m.vertices.push_back(centre(rings.back()));
  for (int j = 0; j < k; ++j) {
    m.faces.emplace_back(c0, id(0, j + 1), id(0, j));
    m.faces.emplace_back(c1, id(s - 1, j), id(s - 1, j + 1));
  }
  if (geometry::volume(m) < 0) {
    for (auto& f : m.faces) std::swap(f[1], f[2]);
  }
  m.part_names = part_names;
  for (const auto& f : m.faces) {
    const Vector3d c = (m.vertices[f[0]] + m.vertices[f[1]] + m.vertices[f[2]]) / 3.0;
    const std::string name = part(c);
    const auto it = std::find(part_names.begin(), part_names.end(), name);
    m.face_parts.push_back(static_cast<int>(it - part_names.begin()));
  }
  return m;
}

void recentre(Mesh& m) {
  const Vector3d c = geometry::bounds(m).center();
  for (auto& v : m.vertices) v -= c;
}

// 0 before t0, then rising as ((t - t0) / (1 - t0))^p to 1 at t = 1.
double late_curve(double t, double t0, double p) {
  return t <= t0 ? 0.0 : std::pow((t - t0) / (1.0 - t0), p);
}

double lerp(double a, double b, double t) {
  return a + (b - a) * t;
}

// ---------------------------------------------------------------------------------- bottle
Generated make_bottle(double length, core::Rng& rng) {
  const double h = length;
  const double radius = std::clamp(rng.uniform(0.13, 0.24) * h, 0.022, 0.05);
  const double neck_r = std::clamp(rng.uniform(0.28, 0.5) * radius, 0.009, 0.019);
  const double cap_r = neck_r + rng.uniform(0.001, 0.003);
  const double cap_h = rng.uniform(0.012, 0.028);
  const double neck_h = rng.uniform(0.08, 0.22) * h;
  const double shoulder_h = rng.uniform(0.1, 0.25) * h;
  const double body_h = h - cap_h - neck_h - shoulder_h;
  static const char* const kShoulders[] = {"straight", "dome", "concave", "s-curve"};
  const int shoulder = rng.uniform_int(0, 3);
  const double taper = rng.uniform(-0.12, 0.12);  // body top radius relative change
  const bool waist = rng.bernoulli(0.35);
  const double waist_depth = waist ? rng.uniform(0.06, 0.16) : 0.0;
  const double waist_at = rng.uniform(0.35, 0.65), waist_width = rng.uniform(0.08, 0.18);
  const double chamfer = rng.uniform(0.1, 0.3) * radius;

  auto body_radius = [&](double z) {
    const double t = z / body_h;
    const double dz = (t - waist_at) / waist_width;
    return radius * (1 + taper * t) * (1 - waist_depth * std::exp(-dz * dz));
  };
  auto shoulder_shape = [&](double t) {  // 1 at the body, 0 at the neck
    switch (shoulder) {
      case 0:
        return 1 - t;
      case 1:
        return std::sqrt(std::max(0.0, 1 - t * t));
      case 2:
        return (1 - t) * (1 - t);
      default:
        return 0.5 * (1 + std::cos(M_PI * t));
    }
  };
  std::vector<std::pair<double, double>> profile;  // (z, r) from the bottom up
  profile.emplace_back(0.0, body_radius(0) - chamfer);
  for (int i = 1; i <= 4; ++i) {
    const double a = 0.5 * M_PI * i / 4;
    profile.emplace_back(chamfer * (1 - std::cos(a)), body_radius(0) - chamfer * (1 - std::sin(a)));
  }
  for (int i = 1; i <= 24; ++i) {
    const double z = chamfer + (body_h - chamfer) * i / 24;
    profile.emplace_back(z, body_radius(z));
  }
  const double r_top = body_radius(body_h);
  for (int i = 1; i <= 16; ++i) {
    const double t = static_cast<double>(i) / 16;
    profile.emplace_back(body_h + shoulder_h * t, neck_r + (r_top - neck_r) * shoulder_shape(t));
  }
  const double neck_top = body_h + shoulder_h + neck_h;
  for (int i = 1; i <= 4; ++i) profile.emplace_back(body_h + shoulder_h + neck_h * i / 4, neck_r);
  profile.emplace_back(neck_top, cap_r);  // the cap's lower rim: a flat annulus
  for (int i = 1; i <= 4; ++i) profile.emplace_back(neck_top + (cap_h - 0.0015) * i / 4, cap_r);
  profile.emplace_back(h, cap_r - 0.0015);

  const int k = 48;
  std::vector<Ring> rings;
  for (const auto& [z, r] : profile) {
    Ring ring;
    for (int j = 0; j < k; ++j) {
      const double a = 2 * M_PI * j / k;
      ring.emplace_back(r * std::cos(a), r * std::sin(a), z);
    }
    rings.push_back(std::move(ring));
  }
  const double z_shoulder = body_h, z_neck = body_h + shoulder_h;
  Generated g;
  g.mesh = loft(rings, {"body", "shoulder", "neck", "cap"}, [&](const Vector3d& c) {
    if (c.z() >= neck_top - 1e-9) return "cap";
    if (c.z() >= z_neck) return "neck";
    if (c.z() >= z_shoulder) return "shoulder";
    return "body";
  });
  g.params = {{"height", h},
              {"radius", radius},
              {"neck_radius", neck_r},
              {"cap_radius", cap_r},
              {"cap_height", cap_h},
              {"neck_height", neck_h},
              {"shoulder_height", shoulder_h},
              {"shoulder", kShoulders[shoulder]},
              {"taper", taper},
              {"waist_depth", waist_depth}};
  return g;
}

// ----------------------------------------------------------------------------------- knife
Generated make_knife(double length, core::Rng& rng) {
  const double handle_l = std::clamp(rng.uniform(0.36, 0.5) * length, 0.085, 0.14);
  const double bolster_l = rng.uniform(0.004, 0.014);
  const double blade_l = length - handle_l - bolster_l;
  const double ha = rng.uniform(0.008, 0.0135);   // handle half height (y)
  const double hb = rng.uniform(0.0055, 0.0095);  // handle half width (z)
  const double hp = rng.uniform(2.2, 4.5);        // superellipse exponent: round to boxy
  const double bulge = rng.uniform(-0.08, 0.15);
  const double blade_h = std::clamp(rng.uniform(0.12, 0.3) * blade_l, 0.014, 0.055);
  const double spine_t = rng.uniform(0.0015, 0.003), edge_t = 0.0004;
  const double spine0 = rng.uniform(0.2, 1.0) * ha;  // spine height at the heel
  const double edge0 = spine0 - blade_h;
  static const char* const kTips[] = {"chef", "drop-point", "sheepsfoot", "rounded", "utility"};
  const int tip = rng.uniform_int(0, 4);
  double tip_y = 0, spine_t0 = 0.6, spine_p = 2, edge_t0 = 0.5, edge_p = 2;
  switch (tip) {
    case 0:
      tip_y = spine0 - 0.2 * blade_h, spine_t0 = 0.55, spine_p = 2.5, edge_t0 = 0.35;
      break;
    case 1:
      tip_y = spine0 - 0.45 * blade_h, spine_t0 = 0.7, spine_p = 1.6, edge_t0 = 0.55;
      break;
    case 2:
      tip_y = edge0 + 0.05 * blade_h, spine_t0 = 0.65, spine_p = 1.4, edge_t0 = 0.98;
      break;
    case 3:
      tip_y = edge0 + 0.5 * blade_h, spine_t0 = 0.8, spine_p = 2, edge_t0 = 0.8;
      break;
    default:
      tip_y = edge0 + 0.25 * blade_h, spine_t0 = 0.85, spine_p = 1.2, edge_t0 = 0.85;
      break;
  }
  edge_p = rng.uniform(1.8, 3.0);

  const int k = 40;
  auto superellipse = [&](double x, double a, double b, double p, double yc) {
    Ring ring;
    for (int j = 0; j < k; ++j) {
      const double t = 2 * M_PI * j / k, c = std::cos(t), s = std::sin(t);
      ring.emplace_back(x, yc + a * std::copysign(std::pow(std::abs(c), 2 / p), c),
                        b * std::copysign(std::pow(std::abs(s), 2 / p), s));
    }
    return ring;
  };
  std::vector<Ring> rings;
  const int nh = 18;
  for (int i = 0; i <= nh; ++i) {
    const double t = static_cast<double>(i) / nh;
    const double end = i == 0 ? 0.55 : i == 1 ? 0.85 : 1.0;  // rounded butt
    const double scale = end * (1 + bulge * std::sin(M_PI * t));
    rings.push_back(superellipse(handle_l * t, ha * scale, hb * scale, hp, 0));
  }
  const double ba = ha * 1.08, bb = hb * 0.9;
  rings.push_back(superellipse(handle_l + 0.3 * bolster_l, ba, bb, 3.0, 0));
  rings.push_back(superellipse(handle_l + 0.7 * bolster_l, 0.5 * (ba + 0.5 * blade_h),
                               0.5 * (bb + spine_t), 4.0, 0.5 * (spine0 + edge0) * 0.5));
  // Blade: a wedge section, thick at the spine (+y) and thin at the edge (-y).
  auto spine_at = [&](double t) { return lerp(spine0, tip_y, late_curve(t, spine_t0, spine_p)); };
  auto edge_at = [&](double t) { return lerp(edge0, tip_y, late_curve(t, edge_t0, edge_p)); };
  const double x0 = handle_l + bolster_l;
  const int nb = 44;
  for (int i = 0; i <= nb; ++i) {
    const double t = std::min(static_cast<double>(i) / nb, 0.995);
    double top = spine_at(t), bottom = edge_at(t);
    if (top - bottom < 0.0008) {
      const double mid = 0.5 * (top + bottom);
      top = mid + 0.0004, bottom = mid - 0.0004;
    }
    const double thick_spine = lerp(spine_t, 0.0007, t);
    Ring ring;
    for (int j = 0; j < k; ++j) {
      const double a = 2 * M_PI * j / k, c = std::cos(a), s = std::sin(a);
      const double u = std::copysign(std::pow(std::abs(c), 2.0 / 6.0), c);  // -1 edge .. 1 spine
      const double half_t = 0.5 * lerp(edge_t, thick_spine, 0.5 * (1 + u));
      ring.emplace_back(x0 + blade_l * t, lerp(bottom, top, 0.5 * (1 + u)),
                        half_t * std::copysign(std::pow(std::abs(s), 2.0 / 6.0), s));
    }
    rings.push_back(std::move(ring));
  }
  Generated g;
  g.mesh = loft(rings, {"handle", "bolster", "blade_edge", "blade_spine"}, [&](const Vector3d& c) {
    if (c.x() < handle_l) return "handle";
    if (c.x() < x0) return "bolster";
    const double t = std::clamp((c.x() - x0) / blade_l, 0.0, 1.0);
    return c.y() >= 0.5 * (spine_at(t) + edge_at(t)) ? "blade_spine" : "blade_edge";
  });
  g.params = {{"length", length},        {"handle_length", handle_l}, {"bolster_length", bolster_l},
              {"blade_length", blade_l}, {"blade_height", blade_h},   {"handle_height", 2 * ha},
              {"handle_width", 2 * hb},  {"handle_exponent", hp},     {"spine_thickness", spine_t},
              {"tip", kTips[tip]}};
  return g;
}

// ----------------------------------------------------------------------------------- spoon
Generated make_spoon(double length, core::Rng& rng) {
  const double bowl_l = std::clamp(rng.uniform(0.26, 0.38) * length, 0.035, 0.085);
  const double neck_l = rng.uniform(0.06, 0.14) * length;
  const double handle_l = length - bowl_l - neck_l;
  const double bowl_w = std::clamp(rng.uniform(0.5, 0.75) * bowl_l, 0.022, 0.055) / 2;
  const double depth = rng.uniform(0.12, 0.25) * bowl_w * 2 * 0.5;
  const double shell = rng.uniform(0.0012, 0.002);
  const double widest = rng.uniform(0.45, 0.65);  // where along the bowl it is widest
  const double neck_w = rng.uniform(0.0025, 0.0045);
  const double end_w = rng.uniform(0.005, 0.011);
  const double handle_t = rng.uniform(0.002, 0.0038);
  const double rise = rng.uniform(0.0, 0.025);  // handle end raised towards +z
  static const char* const kHandles[] = {"taper", "paddle", "straight"};
  const int handle_style = rng.uniform_int(0, 2);

  const int half = 16;
  // A closed section: the top surface from +y to -y, then the bottom back to +y.
  auto section = [&](double x, double w, double zc, double dip, double thick, bool rounded) {
    Ring ring;
    for (int side = 0; side < 2; ++side) {
      for (int j = 0; j < half; ++j) {
        const double theta = M_PI * (j + 0.5) / half;
        const double y = (side == 0 ? 1 : -1) * w * std::cos(theta);
        const double q = y / w;
        double top = zc + dip * (q * q - 1), bottom = top - thick;
        if (rounded) {
          const double r = 0.5 * thick * (1 - std::pow(std::abs(q), 6));
          top = zc + std::max(r, 0.15 * thick);
          bottom = zc - std::max(r, 0.15 * thick);
        }
        ring.emplace_back(x, y, side == 0 ? top : bottom);
      }
    }
    return ring;
  };
  std::vector<Ring> rings;
  const int nh = 26;
  for (int i = 0; i <= nh; ++i) {
    const double t = static_cast<double>(i) / nh;  // 0 at the handle end
    double w = 0;
    switch (handle_style) {
      case 0:
        w = lerp(end_w, neck_w, t);
        break;
      case 1:
        w = lerp(end_w, neck_w, std::pow(t, 0.45));
        break;
      default:
        w = lerp(end_w, neck_w, t * t * t);
        break;
    }
    if (i == 0) w *= 0.6;
    if (i == 1) w *= 0.9;
    const double zc = rise * (1 - t) * (1 - t);
    rings.push_back(section(handle_l * t, w, zc, 0, lerp(handle_t, 0.8 * handle_t, t), true));
  }
  for (int i = 1; i <= 5; ++i) {
    const double t = static_cast<double>(i) / 5;
    rings.push_back(section(handle_l + neck_l * t, neck_w, 0, 0, 0.8 * handle_t, true));
  }
  const double x0 = handle_l + neck_l;
  const int nb = 36;
  for (int i = 1; i <= nb; ++i) {
    const double s = std::min(static_cast<double>(i) / nb, 0.99);
    const double d = s < widest ? (widest - s) / widest : (s - widest) / (1 - widest);
    const double shape = std::sqrt(std::max(0.0, 1 - d * d));
    const double w = std::max(bowl_w * shape, std::max(neck_w * (1 - s), 0.0007));
    const double dip = depth * std::pow(w / bowl_w, 2);
    rings.push_back(section(x0 + bowl_l * s, w, 0, dip, shell, false));
  }
  Generated g;
  g.mesh = loft(rings, {"handle", "neck", "bowl"}, [&](const Vector3d& c) {
    if (c.x() < handle_l) return "handle";
    if (c.x() < x0) return "neck";
    return "bowl";
  });
  g.params = {{"length", length},
              {"bowl_length", bowl_l},
              {"bowl_width", 2 * bowl_w},
              {"bowl_depth", depth},
              {"shell", shell},
              {"neck_length", neck_l},
              {"handle_length", handle_l},
              {"handle_end_width", 2 * end_w},
              {"handle_style", kHandles[handle_style]},
              {"handle_rise", rise}};
  return g;
}

}  // namespace

bool has_generator(const std::string& category) {
  return category == "bottle" || category == "knife" || category == "spoon";
}

Generated generate_object(const Category& category, core::Rng& rng) {
  if (!has_generator(category.name)) {
    throw core::InputError("--category", "'" + category.name + "'",
                           "a category with a generator (bottle, knife, spoon); import meshes "
                           "for others");
  }
  const double length = rng.uniform(category.min_length, category.max_length);
  Generated g = category.name == "bottle"  ? make_bottle(length, rng)
                : category.name == "knife" ? make_knife(length, rng)
                                           : make_spoon(length, rng);
  // Map the generator's part names onto the category's order.
  std::vector<int> remap;
  for (const auto& name : g.mesh.part_names) {
    remap.push_back(category.part_index(name, "categories.yaml: " + category.name + ".parts"));
  }
  for (int& p : g.mesh.face_parts) p = remap[p];
  g.mesh.part_names = category.parts;
  recentre(g.mesh);
  return g;
}

}  // namespace tograsp::objects
