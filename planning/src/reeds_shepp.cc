// Reeds-Shepp (1990) and Dubins (1957) paths: the closed forms of Reeds & Shepp,
// section 8, and the symmetries of section 7 (reeds_shepp.h lists them).
#include "strnav/planning/reeds_shepp.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

namespace strnav::planning {
namespace {

using vehicle::Pose2;
constexpr double kPi = M_PI;
constexpr double kEps = 1e-10;  // a piece this short (unit radius) is no piece

// The angle in (-pi, pi].
double Mod2Pi(double a) {
  double r = std::fmod(a + kPi, 2.0 * kPi);
  if (r <= 0.0) r += 2.0 * kPi;
  return r - kPi;
}
// The angle in [0, 2 pi).
double Mod2PiPositive(double a) {
  double r = std::fmod(a, 2.0 * kPi);
  if (r < 0.0) r += 2.0 * kPi;
  return r >= 2.0 * kPi - kEps ? 0.0 : r;
}
void Polar(double x, double y, double* r, double* theta) {
  *r = std::hypot(x, y);
  *theta = std::atan2(y, x);
}

// A word in unit radius: up to five pieces.
struct Word {
  std::array<PieceType, 5> types{};
  std::array<double, 5> lengths{};
  int n = 0;
};

constexpr PieceType L = PieceType::kLeft, R = PieceType::kRight, S = PieceType::kStraight;

// The goal (x, y, phi) in the start's frame, in turning radii.
struct Goal {
  double x, y, phi;
  double s, c;  // sin phi, cos phi
};

// ---- the formulas of section 8, for the base word of each family -----------------
// Each returns false where its word does not join the origin to the goal.

// (8.1) L+ S+ L+, with the arcs' angles wrapped by `wrap`.
Word LslPieces(const Goal& g, double (*wrap)(double)) {
  double u, t;
  Polar(g.x - g.s, g.y - 1.0 + g.c, &u, &t);
  t = wrap(t);
  return {{L, S, L}, {t, u, wrap(g.phi - t)}, 3};
}

// (8.2) L+ S+ R+, likewise; false where the circles overlap.
bool LsrPieces(const Goal& g, double (*wrap)(double), Word* w) {
  double u1, t1;
  Polar(g.x + g.s, g.y - 1.0 - g.c, &u1, &t1);
  if (u1 * u1 < 4.0) return false;
  const double u = std::sqrt(u1 * u1 - 4.0);
  const double t = wrap(t1 + std::atan2(2.0, u));
  *w = {{L, S, R}, {t, u, wrap(t - g.phi)}, 3};
  return true;
}

// Reeds-Shepp takes (8.1) and (8.2) with forward arcs of at most a half turn.
bool Lsl(const Goal& g, Word* w) {
  *w = LslPieces(g, Mod2Pi);
  return w->lengths[0] >= -kEps && w->lengths[2] >= -kEps;
}

bool Lsr(const Goal& g, Word* w) {
  return LsrPieces(g, Mod2Pi, w) && w->lengths[0] >= -kEps && w->lengths[2] >= -kEps;
}

// (8.3), (8.4) L+ R- L+ and L+ R- L-: the last arc's gear is the sign of v.
bool Lrl(const Goal& g, Word* w) {
  double u1, theta;
  Polar(g.x - g.s, g.y - 1.0 + g.c, &u1, &theta);
  if (u1 > 4.0) return false;
  const double u = -2.0 * std::asin(0.25 * u1);
  const double t = Mod2Pi(theta + 0.5 * u + kPi);
  const double v = Mod2Pi(g.phi - t + u);
  if (t < -kEps || u > kEps) return false;
  *w = {{L, R, L}, {t, u, v}, 3};
  return true;
}

// The first and last arcs of the CCCC words (8.7), (8.8) for middle arcs u, v.
void TauOmega(double u, double v, double xi, double eta, double phi, double* tau, double* omega) {
  const double delta = Mod2Pi(u - v);
  const double a = std::sin(u) - std::sin(delta);
  const double b = std::cos(u) - std::cos(delta) - 1.0;
  const double t1 = std::atan2(eta * a - xi * b, xi * a + eta * b);
  const double t2 = 2.0 * (std::cos(delta) - std::cos(v) - std::cos(u)) + 3.0;
  *tau = t2 < 0.0 ? Mod2Pi(t1 + kPi) : Mod2Pi(t1);
  *omega = Mod2Pi(*tau - u + v - phi);
}

// (8.7) L+ R+ L- R-.
bool Lrlr(const Goal& g, Word* w) {
  const double xi = g.x + g.s, eta = g.y - 1.0 - g.c;
  const double rho = 0.25 * (2.0 + std::hypot(xi, eta));
  if (rho > 1.0) return false;
  const double u = std::acos(rho);
  double t, v;
  TauOmega(u, -u, xi, eta, g.phi, &t, &v);
  if (t < -kEps || v > kEps) return false;
  *w = {{L, R, L, R}, {t, u, -u, v}, 4};
  return true;
}

// (8.8) L+ R- L- R+.
bool LrlrCusps(const Goal& g, Word* w) {
  const double xi = g.x + g.s, eta = g.y - 1.0 - g.c;
  const double rho = (20.0 - xi * xi - eta * eta) / 16.0;
  if (rho < 0.0 || rho > 1.0) return false;
  const double u = -std::acos(rho);
  if (u < -0.5 * kPi) return false;
  double t, v;
  TauOmega(u, u, xi, eta, g.phi, &t, &v);
  if (t < -kEps || v < -kEps) return false;
  *w = {{L, R, L, R}, {t, u, u, v}, 4};
  return true;
}

// (8.9) L+ R-(pi/2) S- L-.
bool Lrsl(const Goal& g, Word* w) {
  double rho, theta;
  Polar(g.x - g.s, g.y - 1.0 + g.c, &rho, &theta);
  if (rho < 2.0) return false;
  const double r = std::sqrt(rho * rho - 4.0);
  const double u = 2.0 - r;
  const double t = Mod2Pi(theta + std::atan2(r, -2.0));
  const double v = Mod2Pi(g.phi - 0.5 * kPi - t);
  if (t < -kEps || u > kEps || v > kEps) return false;
  *w = {{L, R, S, L}, {t, -0.5 * kPi, u, v}, 4};
  return true;
}

// (8.10) L+ R-(pi/2) S- R-.
bool Lrsr(const Goal& g, Word* w) {
  const double xi = g.x + g.s, eta = g.y - 1.0 - g.c;
  double rho, theta;
  Polar(-eta, xi, &rho, &theta);
  if (rho < 2.0) return false;
  const double t = theta, u = 2.0 - rho;
  const double v = Mod2Pi(t + 0.5 * kPi - g.phi);
  if (t < -kEps || u > kEps || v > kEps) return false;
  *w = {{L, R, S, R}, {t, -0.5 * kPi, u, v}, 4};
  return true;
}

// (8.11) L+ R-(pi/2) S- L-(pi/2) R+.
bool Lrslr(const Goal& g, Word* w) {
  const double xi = g.x + g.s, eta = g.y - 1.0 - g.c;
  double rho, theta;
  Polar(xi, eta, &rho, &theta);
  if (rho < 2.0) return false;
  const double u = 4.0 - std::sqrt(rho * rho - 4.0);
  if (u > kEps) return false;
  const double t = Mod2Pi(std::atan2((4.0 - u) * xi - 2.0 * eta, -2.0 * xi + (u - 4.0) * eta));
  const double v = Mod2Pi(t - g.phi);
  if (t < -kEps || v < -kEps) return false;
  *w = {{L, R, S, L, R}, {t, -0.5 * kPi, u, -0.5 * kPi, v}, 5};
  return true;
}

using Formula = bool (*)(const Goal&, Word*);

// ---- the symmetries of section 7 ---------------------------------------------------
PieceType Reflect(PieceType t) { return t == L ? R : t == R ? L : S; }

CurvePath ToPath(const Word& w, double radius_m) {
  CurvePath p;
  p.radius_m = radius_m;
  for (int i = 0; i < w.n; ++i) {
    if (std::abs(w.lengths[i]) > kEps) p.pieces.push_back({w.types[i], w.lengths[i] * radius_m});
  }
  return p;
}

// The formula's word under time-flip and reflection (each on or off), and, when
// `backwards`, for the backwards goal with the pieces in reverse order.
template <typename Visit>
void AllSymmetries(Formula f, const Goal& g, bool backwards, const Visit& visit) {
  Goal base = g;
  if (backwards) {
    base = {g.x * g.c + g.y * g.s, g.x * g.s - g.y * g.c, g.phi, g.s, g.c};
  }
  for (int flip = 0; flip < 2; ++flip) {
    for (int reflect = 0; reflect < 2; ++reflect) {
      const bool negate = flip != reflect;  // phi -> -phi
      const Goal q{flip ? -base.x : base.x, reflect ? -base.y : base.y,
                   negate ? -base.phi : base.phi, negate ? -base.s : base.s, base.c};
      Word w;
      if (!f(q, &w)) continue;
      for (int i = 0; i < w.n; ++i) {
        if (flip) w.lengths[i] = -w.lengths[i];
        if (reflect) w.types[i] = Reflect(w.types[i]);
      }
      if (backwards) {
        std::reverse(w.types.begin(), w.types.begin() + w.n);
        std::reverse(w.lengths.begin(), w.lengths.begin() + w.n);
      }
      visit(w);
    }
  }
}

// Every candidate word for the goal (unit radius), to `visit`.
template <typename Visit>
void EveryWord(const Goal& g, const Visit& visit) {
  for (Formula f : {Lsl, Lsr, Lrlr, LrlrCusps, Lrslr}) AllSymmetries(f, g, false, visit);
  for (Formula f : {Lrl, Lrsl, Lrsr}) {
    AllSymmetries(f, g, false, visit);
    AllSymmetries(f, g, true, visit);
  }
}

bool AtStart(const Goal& g) {
  return std::abs(g.x) < kEps && std::abs(g.y) < kEps && std::abs(g.phi) < kEps;
}

void CheckInputs(const Pose2& start, const Pose2& goal, double radius_m) {
  if (!(std::isfinite(radius_m) && radius_m > 0.0)) {
    throw std::invalid_argument(fmt::format("turning radius {} m: must be positive", radius_m));
  }
  for (const auto& [name, q] : {std::pair<const char*, Pose2>{"start", start}, {"goal", goal}}) {
    if (!std::isfinite(q.x_m) || !std::isfinite(q.y_m) || !std::isfinite(q.yaw_rad)) {
      throw std::invalid_argument(
          fmt::format("{} pose ({}, {}, {}): not finite", name, q.x_m, q.y_m, q.yaw_rad));
    }
  }
}

Goal Normalize(const Pose2& start, const Pose2& goal, double radius_m) {
  const double dx = goal.x_m - start.x_m, dy = goal.y_m - start.y_m;
  const double c = std::cos(start.yaw_rad), s = std::sin(start.yaw_rad);
  const double phi = Mod2Pi(goal.yaw_rad - start.yaw_rad);
  return {(c * dx + s * dy) / radius_m, (-s * dx + c * dy) / radius_m, phi, std::sin(phi),
          std::cos(phi)};
}

CurvePath Shortest(std::vector<CurvePath> candidates) {
  const auto best = std::min_element(
      candidates.begin(), candidates.end(),
      [](const CurvePath& a, const CurvePath& b) { return a.length_m() < b.length_m(); });
  return *best;
}

// ---- Dubins: forward pieces only, angles in [0, 2 pi) ------------------------------
bool DubinsLsl(const Goal& g, Word* w) {
  *w = LslPieces(g, Mod2PiPositive);
  return true;
}

bool DubinsLsr(const Goal& g, Word* w) { return LsrPieces(g, Mod2PiPositive, w); }

// L+ R+ L+: the middle circle touches the start's and the goal's left circles (centres
// c1 = (0, 1), c3); `side` picks one of its two places.
bool DubinsLrl(const Goal& g, int side, Word* w) {
  const double c3x = g.x - g.s, c3y = g.y + g.c;
  double d, theta;
  Polar(c3x, c3y - 1.0, &d, &theta);
  if (d > 4.0) return false;
  const double alpha = theta + side * std::acos(0.25 * d);  // direction c1 -> middle centre
  const double mx = 2.0 * std::cos(alpha), my = 1.0 + 2.0 * std::sin(alpha);
  const double beta = std::atan2(c3y - my, c3x - mx);          // direction middle -> c3
  const double h1 = alpha + 0.5 * kPi, h2 = beta - 0.5 * kPi;  // headings at the junctions
  *w = {{L, R, L}, {Mod2PiPositive(h1), Mod2PiPositive(h1 - h2), Mod2PiPositive(g.phi - h2)}, 3};
  return true;
}

void DubinsBoth(const Goal& g, double radius_m, const std::function<bool(const Goal&, Word*)>& f,
                std::vector<CurvePath>* out) {
  for (int reflect = 0; reflect < 2; ++reflect) {
    const Goal q{g.x, reflect ? -g.y : g.y, reflect ? -g.phi : g.phi, reflect ? -g.s : g.s, g.c};
    Word w;
    if (!f(q, &w)) continue;
    if (reflect) {
      for (int i = 0; i < w.n; ++i) w.types[i] = Reflect(w.types[i]);
    }
    out->push_back(ToPath(w, radius_m));
  }
}

// The pose after `s` metres of one piece from q.
Pose2 Advance(const Pose2& q, PieceType type, double s, double radius_m) {
  Pose2 out = q;
  if (type == S) {
    out.x_m += s * std::cos(q.yaw_rad);
    out.y_m += s * std::sin(q.yaw_rad);
    return out;
  }
  const double k = (type == L ? 1.0 : -1.0) / radius_m;
  out.x_m += (std::sin(q.yaw_rad + k * s) - std::sin(q.yaw_rad)) / k;
  out.y_m += (std::cos(q.yaw_rad) - std::cos(q.yaw_rad + k * s)) / k;
  out.yaw_rad += k * s;
  return out;
}

}  // namespace

double CurvePath::length_m() const {
  double s = 0.0;
  for (const PathPiece& p : pieces) s += std::abs(p.length_m);
  return s;
}

int CurvePath::gear_changes() const {
  int n = 0;
  for (size_t i = 1; i < pieces.size(); ++i)
    n += (pieces[i].length_m < 0.0) != (pieces[i - 1].length_m < 0.0);
  return n;
}

std::string CurvePath::Word() const {
  std::string w;
  for (const PathPiece& p : pieces) {
    w += p.type == L ? 'L' : p.type == R ? 'R' : 'S';
    w += p.length_m < 0.0 ? '-' : '+';
  }
  return w;
}

std::vector<CurvePath> ReedsSheppCandidates(const Pose2& start, const Pose2& goal,
                                            double radius_m) {
  CheckInputs(start, goal, radius_m);
  const Goal g = Normalize(start, goal, radius_m);
  std::vector<CurvePath> out;
  out.reserve(44);
  if (AtStart(g)) {
    CurvePath p;
    p.radius_m = radius_m;
    out.push_back(p);
    return out;
  }
  EveryWord(g, [&](const Word& w) { out.push_back(ToPath(w, radius_m)); });
  return out;
}

double ReedsSheppLength(const Pose2& start, const Pose2& goal, double radius_m) {
  CheckInputs(start, goal, radius_m);
  const Goal g = Normalize(start, goal, radius_m);
  if (AtStart(g)) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  EveryWord(g, [&](const Word& w) {
    double len = 0.0;
    for (int i = 0; i < w.n; ++i) len += std::abs(w.lengths[i]);
    best = std::min(best, len);
  });
  return best * radius_m;
}

CurvePath ShortestReedsShepp(const Pose2& start, const Pose2& goal, double radius_m) {
  return Shortest(ReedsSheppCandidates(start, goal, radius_m));
}

std::vector<CurvePath> DubinsCandidates(const Pose2& start, const Pose2& goal, double radius_m) {
  CheckInputs(start, goal, radius_m);
  const Goal g = Normalize(start, goal, radius_m);
  std::vector<CurvePath> out;
  DubinsBoth(g, radius_m, DubinsLsl, &out);
  DubinsBoth(g, radius_m, DubinsLsr, &out);
  for (int side : {-1, 1}) {
    DubinsBoth(
        g, radius_m, [side](const Goal& q, Word* w) { return DubinsLrl(q, side, w); }, &out);
  }
  return out;
}

CurvePath ShortestDubins(const Pose2& start, const Pose2& goal, double radius_m) {
  return Shortest(DubinsCandidates(start, goal, radius_m));
}

Pose2 PoseAlong(const Pose2& start, const CurvePath& path, double s_m) {
  Pose2 q = start;
  double left = std::max(0.0, s_m);
  for (const PathPiece& p : path.pieces) {
    const double len = std::abs(p.length_m);
    const double take = std::min(len, left);
    q = Advance(q, p.type, p.length_m < 0.0 ? -take : take, path.radius_m);
    left -= take;
    if (left <= 0.0) break;
  }
  return q;
}

bool VisitSamples(const Pose2& start, const CurvePath& path, double step_m,
                  const std::function<bool(const PathSample&)>& visit) {
  if (!(std::isfinite(step_m) && step_m > 0.0)) {
    throw std::invalid_argument(fmt::format("step_m {}: must be positive", step_m));
  }
  PathSample sample{start, !path.pieces.empty() && path.pieces.front().length_m < 0.0, 0.0};
  if (!visit(sample)) return false;
  for (const PathPiece& p : path.pieces) {
    const double len = std::abs(p.length_m), s0 = sample.s_m;
    const Pose2 piece_start = sample.pose;
    const int n = std::max(1, static_cast<int>(std::ceil(len / step_m - 1e-9)));
    const bool reverse = p.length_m < 0.0;
    for (int i = 1; i <= n; ++i) {
      const double s = len * i / n;
      sample = {Advance(piece_start, p.type, reverse ? -s : s, path.radius_m), reverse, s0 + s};
      if (!visit(sample)) return false;
    }
  }
  return true;
}

std::vector<PathSample> SamplePath(const Pose2& start, const CurvePath& path, double step_m) {
  std::vector<PathSample> out;
  VisitSamples(start, path, step_m, [&out](const PathSample& s) {
    out.push_back(s);
    return true;
  });
  return out;
}

}  // namespace strnav::planning
