#include "tograsp/objects/import.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "tograsp/core/error.hpp"
#include "tograsp/geometry/sampling.hpp"
#include "tograsp/geometry/symmetry.hpp"

namespace tograsp::objects {

using Eigen::Matrix3d;
using Eigen::Vector3d;

namespace {

// Spread (5th to 95th percentile) of coordinate `axis` over the points for which `select`.
template <class Pred>
double spread(const std::vector<Vector3d>& pts, int axis, Pred select) {
  std::vector<double> v;
  for (const auto& p : pts) {
    if (select(p)) v.push_back(p[axis]);
  }
  if (v.size() < 10) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() * 95 / 100] - v[v.size() * 5 / 100];
}

// The larger of two measures over the smaller (how clearly they differ).
double ratio(double a, double b) {
  return std::max(a, b) / std::max(std::min(a, b), 1e-12);
}

double end_fraction_value(const std::vector<Vector3d>& pts, double fraction, bool high) {
  std::vector<double> x;
  for (const auto& p : pts) x.push_back(p.x());
  std::sort(x.begin(), x.end());
  const double lo = x.front(), hi = x.back();
  return high ? hi - fraction * (hi - lo) : lo + fraction * (hi - lo);
}

// How concave the cross-sections of x in [from, to] are: the median over slabs across the main
// axis of the slab's spread through the object (z) over its local thickness (the median z
// spread in narrow bins across it). A spoon's bowl is a curved shell (1.8-2.8 on procedural
// spoons, 1.13 on the YCB scan); a handle is a flat bar (about 1).
double concavity(const std::vector<Vector3d>& pts, double from, double to) {
  constexpr int kSlabs = 6, kBins = 10;
  std::vector<double> per_slab;
  for (int s = 0; s < kSlabs; ++s) {
    const double a = from + (to - from) * s / kSlabs, b = from + (to - from) * (s + 1) / kSlabs;
    std::vector<Vector3d> slab;
    for (const auto& p : pts)
      if (p.x() >= a && p.x() <= b) slab.push_back(p);
    auto all = [](const Vector3d&) { return true; };
    const double width = spread(slab, 1, all), depth = spread(slab, 2, all);
    if (width <= 0 || depth <= 0) continue;
    double y0 = 1e9;
    for (const auto& p : slab) y0 = std::min(y0, p.y());
    std::vector<double> local;
    for (int k = 0; k < kBins; ++k) {
      const double lo = y0 + 0.1 * width + 0.8 * width * k / kBins;
      const double t = spread(slab, 2, [&](const Vector3d& p) {
        return p.y() >= lo && p.y() < lo + 0.8 * width / kBins;
      });
      if (t > 0) local.push_back(t);
    }
    if (local.empty()) continue;
    std::nth_element(local.begin(), local.begin() + local.size() / 2, local.end());
    per_slab.push_back(depth / std::max(local[local.size() / 2], 1e-6));
  }
  if (per_slab.empty()) return 1;
  std::nth_element(per_slab.begin(), per_slab.begin() + per_slab.size() / 2, per_slab.end());
  return per_slab[per_slab.size() / 2];
}

// The end a category's rules look for; null for a category without rules.
const char* tip_name(const Category& category) {
  return category.name == "bottle"  ? "cap"
         : category.name == "knife" ? "blade"
         : category.name == "spoon" ? "bowl"
                                    : nullptr;
}

}  // namespace

std::string axis_text(const Vector3d& d) {
  int a = 0;
  d.cwiseAbs().maxCoeff(&a);
  if (std::abs(d[a]) > std::cos(20 * M_PI / 180))
    return fmt::format("{}{}", d[a] > 0 ? '+' : '-', "xyz"[a]);
  return fmt::format("{:.2f},{:.2f},{:.2f}", d.x(), d.y(), d.z());
}

double sure_ends(const Category& category) {
  return category.name == "knife" ? 1.3 : 1.4;
}

Matrix3d canonical_rotation(const geometry::Mesh& mesh, const Category& category, Ends* ends,
                            const Vector3d* up) {
  Ends unused;
  Ends& e = ends ? *ends : unused;
  core::Rng rng(7);
  const auto samples = geometry::sample_surface(mesh, 20000, rng);
  Vector3d mean = Vector3d::Zero();
  for (const auto& p : samples.points) mean += p;
  mean /= static_cast<double>(samples.points.size());
  Matrix3d cov = Matrix3d::Zero();
  for (const auto& p : samples.points) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Matrix3d> eig(cov);
  // Rows: principal axes, largest variance first.
  Matrix3d r;
  r.row(0) = eig.eigenvectors().col(2).transpose();
  r.row(1) = eig.eigenvectors().col(1).transpose();
  r.row(2) = eig.eigenvectors().col(0).transpose();
  auto in_frame = [&](const Matrix3d& rot) {
    std::vector<Vector3d> q;
    for (const auto& p : samples.points) q.push_back(rot * (p - mean));
    return q;
  };
  auto flip = [](Matrix3d& rot, int a, int b) { rot.row(a) *= -1, rot.row(b) *= -1; };
  std::vector<Vector3d> q = in_frame(r);
  const double lo15 = end_fraction_value(q, 0.15, false), hi15 = end_fraction_value(q, 0.15, true);
  auto low_end = [&](const Vector3d& p) { return p.x() <= lo15; };
  auto high_end = [&](const Vector3d& p) { return p.x() >= hi15; };
  e = Ends{};
  if (const char* tip_end = tip_name(category)) {
    // Each cue: its measure at the +x and the -x end of the principal frame, and its weight.
    // The vote > 0 says the +x end is the category's tip (cap, blade, bowl).
    struct Cue {
      const char* name;
      double at_plus, at_minus, weight;  // weight < 0: the tip is where the measure is smaller
    };
    std::vector<Cue> cues;
    if (category.name == "bottle") {  // the narrower end (neck, cap)
      cues.push_back({"width", spread(q, 1, high_end) + spread(q, 2, high_end),
                      spread(q, 1, low_end) + spread(q, 2, low_end), -1});
    } else if (category.name == "knife") {  // the thinner end (z spread): the blade
      cues.push_back({"thickness", spread(q, 2, high_end), spread(q, 2, low_end), -1});
    } else {  // the more concave (counted twice: it is the bowl's own shape) and wider end
      const double lo20 = end_fraction_value(q, 0.2, false),
                   hi20 = end_fraction_value(q, 0.2, true);
      cues.push_back({"width", spread(q, 1, high_end), spread(q, 1, low_end), 1});
      cues.push_back({"concavity", concavity(q, hi20, end_fraction_value(q, 0.0, true)),
                      concavity(q, end_fraction_value(q, 0.0, false), lo20), 2});
    }
    double vote = 0;
    for (const auto& cue : cues)
      vote += cue.weight * std::log(std::max(cue.at_plus, 1e-12) / std::max(cue.at_minus, 1e-12));
    e.contrast = std::exp(std::abs(vote));
    e.sure = e.contrast >= sure_ends(category);
    const bool tip_at_plus = up ? r.row(0).dot(*up) > 0 : vote > 0;
    if (!tip_at_plus) flip(r, 0, 1);
    for (const auto& cue : cues) {
      const double tip = tip_at_plus ? cue.at_plus : cue.at_minus;
      const double other = tip_at_plus ? cue.at_minus : cue.at_plus;
      e.cues += fmt::format("{}{} {:.2f}", e.cues.empty() ? "" : ", ", cue.name,
                            tip / std::max(other, 1e-12));
    }
    e.cues += fmt::format(" ({} end over the other)", tip_end);
    e.tip_direction = r.row(0).transpose();
    if (up) {
      const double cosine = r.row(0).dot(up->normalized());
      if (cosine < std::cos(45 * M_PI / 180))
        throw core::InputError(
            "--up", axis_text(*up),
            fmt::format("an axis within 45 deg of the object's long axis (the file's {}; it is "
                        "{:.0f} deg from it)",
                        axis_text(e.tip_direction),
                        std::acos(std::clamp(cosine, -1.0, 1.0)) * 180 / M_PI));
    }
  }

  Matrix3d out;
  if (category.name == "bottle") {
    out.row(2) = r.row(0);
    out.row(0) = r.row(1);
    out.row(1) = out.row(2).cross(out.row(0));
    return out;
  }
  if (category.name == "knife") {
    // The spine side of the blade is thicker.
    q = in_frame(r);
    const double mid = 0.5 * (end_fraction_value(q, 0.0, false) + end_fraction_value(q, 0.0, true));
    auto blade = [&](const Vector3d& p) { return p.x() > mid; };
    std::vector<double> ys;
    for (const auto& p : q) {
      if (blade(p)) ys.push_back(p.y());
    }
    std::sort(ys.begin(), ys.end());
    const double ymid = ys.empty() ? 0 : ys[ys.size() / 2];
    const double upper = spread(q, 2, [&](const Vector3d& p) { return blade(p) && p.y() > ymid; });
    const double lower = spread(q, 2, [&](const Vector3d& p) { return blade(p) && p.y() <= ymid; });
    if (lower > upper) flip(r, 1, 2);
    out = r;
    out.row(2) = out.row(0).cross(out.row(1));
    return out;
  }
  if (category.name == "spoon") {
    // The bowl's rim lies above its centre (+z).
    q = in_frame(r);
    const double bowl_start = end_fraction_value(q, 0.25, true);
    const double half_width =
        0.5 * spread(q, 1, [&](const Vector3d& p) { return p.x() >= bowl_start; });
    double rim = 0, centre = 0;
    int n_rim = 0, n_centre = 0;
    for (const auto& p : q) {
      if (p.x() < bowl_start) continue;
      if (std::abs(p.y()) > 0.6 * half_width) rim += p.z(), ++n_rim;
      if (std::abs(p.y()) < 0.3 * half_width) centre += p.z(), ++n_centre;
    }
    if (n_rim && n_centre && rim / n_rim < centre / n_centre) flip(r, 2, 1);
    out = r;
    out.row(1) = out.row(2).cross(out.row(0));
    return out;
  }
  out = r;  // principal axes only
  out.row(2) = out.row(0).cross(out.row(1));
  return out;
}

namespace {

// Separate runs of the y values: the prongs cut by one slice. A gap is wider than `gap` and
// than ten times the mean spacing of the values (sparse samples of a large object leave gaps).
int runs(std::vector<double> y, double gap) {
  if (y.size() < 2) return static_cast<int>(y.size());
  std::sort(y.begin(), y.end());
  gap = std::max(gap, 10 * (y.back() - y.front()) / static_cast<double>(y.size()));
  int n = 1;
  for (std::size_t i = 1; i < y.size(); ++i) n += y[i] - y[i - 1] > gap;
  return n;
}

}  // namespace

CategoryFit category_fit(const geometry::Mesh& canonical, const Category& category) {
  core::Rng rng(11);
  const auto samples = geometry::sample_surface(canonical, 20000, rng);
  // The category's main axis first, then the next two in cyclic order: for a bottle (z) x and
  // y, for a knife or a spoon (x) across (y) and through (z).
  const bool bottle = category.name == "bottle";
  const int m = geometry::main_axis(category.symmetry);
  std::vector<Vector3d> q;
  for (const auto& p : samples.points) q.emplace_back(p[m], p[(m + 1) % 3], p[(m + 2) % 3]);
  auto all = [](const Vector3d&) { return true; };
  const double length = spread(q, 0, all);
  const double lo = end_fraction_value(q, 0.0, false), hi = end_fraction_value(q, 0.0, true);
  auto part = [&](double from, double to) {  // shares of the length from the low end
    return [&, from, to](const Vector3d& p) {
      return p.x() >= lo + from * (hi - lo) && p.x() <= lo + to * (hi - lo);
    };
  };
  CategoryFit f;
  f.aspect = length / std::max({spread(q, 1, all), spread(q, 2, all), 1e-9});
  // The middle 40 % (a bottle's body), or the +x fifth (a knife's blade end, a spoon's bowl).
  const auto section = bottle ? part(0.3, 0.7) : part(0.8, 1.0);
  const double across = spread(q, 1, section), through = spread(q, 2, section);
  f.flatness = bottle ? std::min(across, through) / std::max({across, through, 1e-9})
                      : through / std::max(across, 1e-9);
  const double at_hi = spread(q, 1, part(0.8, 1.0)), at_lo = spread(q, 1, part(0.0, 0.2));
  f.end_ratio = ratio(at_hi, at_lo);
  // Prongs: slices 4-10 % in from each end, the most separate runs across (gaps over 1.5 mm
  // and over ten times the mean spacing).
  for (const double from : {0.04, 0.07, 0.10})
    for (const double at : {from, 1 - from}) {
      std::vector<double> y;
      for (const auto& p : q)
        if (part(at - 0.01, at + 0.01)(p)) y.push_back(p.y());
      f.prongs = std::max(f.prongs, runs(y, 0.0015));
    }
  auto refuse = [&](const std::string& why) {
    if (f.plausible) f.plausible = false, f.reason = why;
  };
  if (bottle) {
    if (f.aspect < 1.3) refuse("not elongated enough for a bottle (length / width below 1.3)");
    if (f.aspect > 7) refuse("too slender for a bottle (length / width above 7)");
    if (f.flatness < 0.4) refuse("a body too flat for a bottle (thickness / width below 0.4)");
  } else if (category.name == "knife") {
    if (f.aspect < 4) refuse("not elongated enough for a knife (length / width below 4)");
  } else if (category.name == "spoon") {
    if (f.aspect < 3) refuse("not elongated enough for a spoon (length / width below 3)");
    if (f.end_ratio < 1.2) refuse("no end wider than the other, as a spoon's bowl (below 1.2)");
  }
  if ((category.name == "knife" || category.name == "spoon") && f.prongs >= 3)
    refuse(fmt::format("an end cut into {} prongs, as a fork's", f.prongs));
  return f;
}

void require_category_fit(const geometry::Mesh& canonical, const Category& category,
                          const std::string& where) {
  const CategoryFit fit = category_fit(canonical, category);
  if (!fit.plausible)
    throw core::InputError(
        where, "shape",
        fmt::format("the shape of a {} (refused: {}; length / width {:.2f}, thickness / width "
                    "{:.2f}, ends {:.2f}, {} prongs; --force to take it anyway)",
                    category.name, fit.reason, fit.aspect, fit.flatness, fit.end_ratio,
                    fit.prongs));
}

Imported import_mesh(const std::filesystem::path& file, const Category& category,
                     const geometry::MeshLoadOptions& options, const ImportChoices& choices) {
  if (choices.up && choices.flip)
    throw core::InputError("--up", "given with --flip", "one of them");
  geometry::Mesh mesh = geometry::load_mesh(file, options);
  Ends ends;
  Matrix3d rot = canonical_rotation(mesh, category, &ends, choices.up ? &*choices.up : nullptr);
  if (choices.flip) rot = geometry::upright_end_turn(category.symmetry) * rot;
  Eigen::Affine3d t = Eigen::Affine3d::Identity();
  t.linear() = rot * options.scale;
  for (auto& v : mesh.vertices) v = rot * v;
  const Vector3d centre = geometry::bounds(mesh).center();
  for (auto& v : mesh.vertices) v -= centre;
  t.translation() = -centre;
  const double length = geometry::bounds(mesh).sizes().maxCoeff();
  if (length < 0.5 * category.min_length || length > 2.0 * category.max_length) {
    throw core::InputError(
        file.string(), "--scale",
        fmt::format("a scale that makes the {} {:.2f}-{:.2f} m long (it is "
                    "{:.4g} m)",
                    category.name, category.min_length, category.max_length, length));
  }
  if (!choices.force) require_category_fit(mesh, category, file.string());
  if (!ends.sure && !choices.up && !choices.flip) {
    const char* tip = tip_name(category);
    throw core::InputError(
        file.string(), "frame",
        fmt::format("ends the {} rules can tell apart (refused: {}, contrast {:.2f} below {:.2f}; "
                    "the rules take the file's {} for the {}'s {}): look at the mesh, then give "
                    "--up AXIS, the file's axis towards its {} (--up {} keeps the rules' "
                    "choice), or --flip to turn it",
                    category.name, ends.cues, ends.contrast, sure_ends(category),
                    axis_text(ends.tip_direction), category.name, tip, tip,
                    axis_text(ends.tip_direction)));
  }
  return {std::move(mesh), t, std::move(ends)};
}

Eigen::Vector3d parse_up_direction(const std::string& text, const std::string& where) {
  constexpr const char* kExpected = "a signed file axis (+x, -x, +y, -y, +z, -z) or x,y,z";
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  if (text.size() == 2 && (text[0] == '+' || text[0] == '-') && text[1] >= 'x' && text[1] <= 'z') {
    d[text[1] - 'x'] = text[0] == '+' ? 1 : -1;
    return d;
  }
  std::istringstream in(text);
  char c1 = 0, c2 = 0;
  if (!(in >> d.x() >> c1 >> d.y() >> c2 >> d.z()) || c1 != ',' || c2 != ',' || !in.eof() ||
      !d.allFinite() || d.norm() < 1e-9)
    throw core::InputError(where, text, kExpected);
  return d.normalized();
}

}  // namespace tograsp::objects
