// Implementations of SO2, SE2, SO3 and SE3 (conventions and references: so2.h).
//
// Numerics. Every closed form used here is a ratio f(x) / x^n whose numerator vanishes at
// x = 0. They come in two kinds:
//  - Without cancellation: sin x / x, (1 - cos x) / x^2 = (1/2) (sin(x/2) / (x/2))^2 and
//    (x/2) cot(x/2) = cos(x/2) / (sin(x/2) / (x/2)). Their closed forms are accurate to a
//    few ulp at every x except the 0/0 at x = 0, so below kTinyAngle = 1e-4 a 3-term
//    Taylor series is used (truncation error < x^6 / 7! < 2e-28).
//  - With cancellation: (x - sin x) / x^3, (cos x - 1 + x^2/2) / x^4 and
//    (2x - 3 sin x + x cos x) / (2 x^5). Evaluated directly, their relative error is about
//    c eps / x^2 (c eps / x^4 for the last one; c ~ 6 to 50, eps = 2.2e-16), i.e. all digits
//    are lost near 0. Below kSeriesAngle = 1.5 a 10-term Taylor series is used instead
//    (first omitted term <= 1.5^20 / 23! ~ 1.3e-19, i.e. < 1e-18 relative); at and above 1.5 the
//    closed forms are accurate to better than 5e-15 relative. The test suite checks both sides of
//    every switch against long double references (observed error ~1e-15).
// For SO(3) and SE(3) the Jacobians are written with the unit axis a = phi / theta, so the
// coefficients that multiply powers of [a]x stay bounded and Exp, Log, Jl and Jr cannot
// overflow for large angles. (The inverse Jacobians grow like theta and are singular at
// theta = 2 pi k, as the true matrices are.)
#include <array>
#include <cmath>

#include "strnav/optimization/se2.h"
#include "strnav/optimization/se3.h"
#include "strnav/optimization/so2.h"
#include "strnav/optimization/so3.h"

namespace strnav::opt {
namespace {

constexpr double kPi = 3.14159265358979323846264338327950288;
constexpr double kTinyAngle = 1e-4;
constexpr double kSeriesAngle = 1.5;
constexpr int kSeriesTerms = 10;

// 1 / n! for n = 0..25 (n! itself is exact in double up to 22!).
constexpr std::array<double, 26> MakeInverseFactorials() {
  std::array<double, 26> inv{};
  double factorial = 1.0;
  for (int n = 0; n < 26; ++n) {
    if (n > 0) factorial *= n;
    inv[n] = 1.0 / factorial;
  }
  return inv;
}
constexpr std::array<double, 26> kInvFactorial = MakeInverseFactorials();

// sum_{k=0}^{terms-1} (-1)^k x2^k / (2k + m)!, by Horner's rule in x2 = x^2. These are the
// Taylor series of the "remainders" of sin and cos: m = 1: sin x / x; m = 2:
// (1 - cos x) / x^2; m = 3: (x - sin x) / x^3; m = 4: (cos x - 1 + x^2/2) / x^4;
// m = 5: (sin x - x + x^3/6) / x^5.
double AlternatingSeries(double x2, int m, int terms) {
  double r = kInvFactorial[2 * (terms - 1) + m];
  for (int k = terms - 2; k >= 0; --k) r = kInvFactorial[2 * k + m] - x2 * r;
  return r;
}

// sin x / x.
double SinXOverX(double x) {
  if (std::abs(x) < kTinyAngle) return AlternatingSeries(x * x, 1, 3);
  return std::sin(x) / x;
}

// (1 - cos x) / x^2 = (1/2) (sin(x/2) / (x/2))^2: the half-angle form has no cancellation.
double OneMinusCosOverX2(double x) {
  const double s = SinXOverX(0.5 * x);
  return 0.5 * s * s;
}

// (x - sin x) / x^3.
double XMinusSinOverX3(double x) {
  if (std::abs(x) < kSeriesAngle) return AlternatingSeries(x * x, 3, kSeriesTerms);
  return (1.0 - SinXOverX(x)) / (x * x);
}

// (x - sin x) / x = 1 - sin x / x.
double OneMinusSinXOverX(double x) {
  if (std::abs(x) < kSeriesAngle) return x * x * AlternatingSeries(x * x, 3, kSeriesTerms);
  return 1.0 - SinXOverX(x);
}

// (x - sin x) / x^2.
double XMinusSinOverX2(double x) {
  if (std::abs(x) < kSeriesAngle) return x * AlternatingSeries(x * x, 3, kSeriesTerms);
  return (1.0 - SinXOverX(x)) / x;
}

// (x^2 + 2 cos x - 2) / (2 x^2) = 1/2 - (1 - cos x) / x^2 = x^2 (cos x - 1 + x^2/2) / x^4.
double HalfMinusOneMinusCosOverX2(double x) {
  if (std::abs(x) < kSeriesAngle) return x * x * AlternatingSeries(x * x, 4, kSeriesTerms);
  return 0.5 - OneMinusCosOverX2(x);
}

// (2x - 3 sin x + x cos x) / (2 x^2). With sin x = x - x^3/6 + x^5 S5 and
// cos x = 1 - x^2/2 + x^4 S4 the numerator is x^5 (S4 - 3 S5), hence the series form.
double SE3QFourthCoefficient(double x) {
  if (std::abs(x) < kSeriesAngle) {
    const double x2 = x * x;
    const double s4 = AlternatingSeries(x2, 4, kSeriesTerms);
    const double s5 = AlternatingSeries(x2, 5, kSeriesTerms);
    return 0.5 * x2 * x * (s4 - 3.0 * s5);
  }
  return (2.0 - 3.0 * SinXOverX(x) + std::cos(x)) / (2.0 * x);
}

// (x/2) cot(x/2) = cos(x/2) / (sin(x/2) / (x/2)). Unbounded at x = 2 pi k, k != 0.
double HalfXCotHalfX(double x) {
  const double h = 0.5 * x;
  return std::cos(h) / SinXOverX(h);
}

// 1 - (x/2) cot(x/2). With h = x/2: 1 - h cot h = (sin h - h cos h) / sin h and
// sin h - h cos h = h^3 (S2(h) - S3(h)) (S2 = (1 - cos)/x^2, S3 = (x - sin)/x^3), so
// 1 - h cot h = x^2 (S2(h) - S3(h)) / (4 sinc(h)), free of cancellation (S2 - S3 ~ 1/3).
double OneMinusHalfXCotHalfX(double x) {
  if (std::abs(x) < kSeriesAngle) {
    const double h = 0.5 * x;
    return x * x * (OneMinusCosOverX2(h) - XMinusSinOverX3(h)) / (4.0 * SinXOverX(h));
  }
  return 1.0 - HalfXCotHalfX(x);
}

// |v|, without overflow or underflow of the squared norm.
template <typename Derived>
double SafeNorm(const Eigen::MatrixBase<Derived>& v) {
  const double n = v.norm();
  if (n > 1e-150 && n < 1e150) return n;
  return v.stableNorm();  // also 0 for the zero vector, NaN for NaN input
}

// [a]x^2 = a a^T - |a|^2 I (exact identity for any a).
Eigen::Matrix3d HatSquared(const Eigen::Vector3d& a) {
  return a * a.transpose() - a.squaredNorm() * Eigen::Matrix3d::Identity();
}

Eigen::Quaterniond NormalizedOrIdentity(const Eigen::Quaterniond& q) {
  double n = q.coeffs().norm();
  if (!(n > 1e-150 && n < 1e150)) n = q.coeffs().stableNorm();
  if (n == 0.0) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(Eigen::Vector4d(q.coeffs() / n));
}

}  // namespace

// ---------------------------------------------------------------------------------------
// SO2
// ---------------------------------------------------------------------------------------

SO2::SO2(double angle_rad) : cos_(std::cos(angle_rad)), sin_(std::sin(angle_rad)) {}

SO2 SO2::Exp(double theta) { return SO2(theta); }

SO2 SO2::FromCosSin(double cos_theta, double sin_theta) {
  const double n = std::hypot(cos_theta, sin_theta);
  if (n == 0.0) return SO2();
  return SO2(cos_theta / n, sin_theta / n, 0);
}

SO2 SO2::FromMatrix(const Eigen::Matrix2d& R) {
  // argmin over rotations Q of |Q - R|_F: maximize trace(Q^T R) = c (R00 + R11) +
  // s (R10 - R01) over c^2 + s^2 = 1.
  return FromCosSin(0.5 * (R(0, 0) + R(1, 1)), 0.5 * (R(1, 0) - R(0, 1)));
}

double SO2::Log() const {
  const double theta = std::atan2(sin_, cos_);
  return theta <= -kPi ? kPi : theta;  // atan2 returns -pi for sin = -0: map to +pi
}

SO2 SO2::Inverse() const { return SO2(cos_, -sin_, 0); }

SO2 SO2::operator*(const SO2& other) const {
  const double c = cos_ * other.cos_ - sin_ * other.sin_;
  const double s = sin_ * other.cos_ + cos_ * other.sin_;
  // For c^2 + s^2 = 1 + e, scaling by (3 - (1 + e)) / 2 leaves a norm error O(e^2).
  const double k = 0.5 * (3.0 - (c * c + s * s));
  return SO2(k * c, k * s, 0);
}

Eigen::Vector2d SO2::Act(const Eigen::Vector2d& p) const {
  return Eigen::Vector2d(cos_ * p.x() - sin_ * p.y(), sin_ * p.x() + cos_ * p.y());
}

Eigen::Matrix2d SO2::Matrix() const {
  Eigen::Matrix2d R;
  R << cos_, -sin_, sin_, cos_;
  return R;
}

Eigen::Matrix2d SO2::Hat(double theta) {
  Eigen::Matrix2d M;
  M << 0.0, -theta, theta, 0.0;
  return M;
}

double SO2::Vee(const Eigen::Matrix2d& M) { return 0.5 * (M(1, 0) - M(0, 1)); }

bool SO2::IsApprox(const SO2& other, double tol) const {
  return std::abs(cos_ - other.cos_) <= tol && std::abs(sin_ - other.sin_) <= tol;
}

// ---------------------------------------------------------------------------------------
// SE2
// ---------------------------------------------------------------------------------------

SE2::SE2(double x, double y, double theta) : rotation_(theta), translation_(x, y) {}

SE2::SE2(const SO2& rotation, const Eigen::Vector2d& translation)
    : rotation_(rotation), translation_(translation) {}

SE2 SE2::FromMatrix(const Eigen::Matrix3d& T) {
  return SE2(SO2::FromMatrix(T.topLeftCorner<2, 2>()), T.topRightCorner<2, 1>());
}

SE2 SE2::Exp(const Tangent& xi) {
  // t = V(theta) rho, V = [a -b; b a], a = sin(theta)/theta, b = (1 - cos(theta))/theta.
  // Sola 2018, App. "SE(2)", exponential map.
  const double theta = xi.z();
  const double a = SinXOverX(theta);
  const double b = theta * OneMinusCosOverX2(theta);
  const Eigen::Vector2d t(a * xi.x() - b * xi.y(), b * xi.x() + a * xi.y());
  return SE2(SO2(theta), t);
}

SE2::Tangent SE2::Log() const {
  // rho = V^-1 t, V^-1 = [A B; -B A], A = (theta/2) cot(theta/2), B = theta/2
  // (the inverse of [a -b; b a] is [a b; -b a] / (a^2 + b^2), a^2 + b^2 = (2 sin(theta/2) /
  // theta)^2). Sola 2018, App. "SE(2)", logarithmic map.
  const double theta = rotation_.Log();
  const double A = HalfXCotHalfX(theta);
  const double B = 0.5 * theta;
  const Eigen::Vector2d& t = translation_;
  return Tangent(A * t.x() + B * t.y(), -B * t.x() + A * t.y(), theta);
}

SE2 SE2::Inverse() const {
  const SO2 r_inv = rotation_.Inverse();
  return SE2(r_inv, -(r_inv * translation_));
}

SE2 SE2::operator*(const SE2& other) const {
  return SE2(rotation_ * other.rotation_, rotation_ * other.translation_ + translation_);
}

Eigen::Vector2d SE2::Act(const Eigen::Vector2d& p) const { return rotation_ * p + translation_; }

Eigen::Matrix3d SE2::Matrix() const {
  Eigen::Matrix3d T = Eigen::Matrix3d::Identity();
  T.topLeftCorner<2, 2>() = rotation_.Matrix();
  T.topRightCorner<2, 1>() = translation_;
  return T;
}

SE2::Jacobian SE2::Adjoint() const {
  // Ad = [R, -[1]x t; 0, 1] with [1]x = [0 -1; 1 0], i.e. the last column is (t_y, -t_x).
  // Sola 2018, App. "SE(2)", adjoint.
  Jacobian ad = Jacobian::Identity();
  ad.topLeftCorner<2, 2>() = rotation_.Matrix();
  ad(0, 2) = translation_.y();
  ad(1, 2) = -translation_.x();
  return ad;
}

Eigen::Matrix3d SE2::Hat(const Tangent& xi) {
  Eigen::Matrix3d M;
  M << 0.0, -xi.z(), xi.x(), xi.z(), 0.0, xi.y(), 0.0, 0.0, 0.0;
  return M;
}

SE2::Tangent SE2::Vee(const Eigen::Matrix3d& M) {
  return Tangent(M(0, 2), M(1, 2), 0.5 * (M(1, 0) - M(0, 1)));
}

SE2::Jacobian SE2::Jl(const Tangent& xi) {
  // Jl = [a -b c1 rx + c2 ry; b a -c2 rx + c1 ry; 0 0 1], a = sin/theta,
  // b = (1 - cos)/theta, c1 = (theta - sin)/theta^2, c2 = (1 - cos)/theta^2. This is
  // Sola 2018, eq. (164), written out: its last column, (theta rx + ry - ry cos - rx sin,
  // -rx + theta ry + rx cos - ry sin) / theta^2, equals (c1 rx + c2 ry, -c2 rx + c1 ry).
  const double theta = xi.z();
  const double a = SinXOverX(theta);
  const double c2 = OneMinusCosOverX2(theta);
  const double b = theta * c2;
  const double c1 = XMinusSinOverX2(theta);
  Jacobian J;
  J << a, -b, c1 * xi.x() + c2 * xi.y(),  //
      b, a, -c2 * xi.x() + c1 * xi.y(),   //
      0.0, 0.0, 1.0;
  return J;
}

SE2::Jacobian SE2::Jr(const Tangent& xi) { return Jl(-xi); }  // Sola 2018, eq. (163)

SE2::Jacobian SE2::JlInv(const Tangent& xi) {
  // [V, w; 0, 1]^-1 = [V^-1, -V^-1 w; 0, 1], V^-1 as in Log().
  const double theta = xi.z();
  const double c1 = XMinusSinOverX2(theta);
  const double c2 = OneMinusCosOverX2(theta);
  const Eigen::Vector2d w(c1 * xi.x() + c2 * xi.y(), -c2 * xi.x() + c1 * xi.y());
  const double A = HalfXCotHalfX(theta);
  const double B = 0.5 * theta;
  Jacobian J;
  J << A, B, -(A * w.x() + B * w.y()),   //
      -B, A, -(-B * w.x() + A * w.y()),  //
      0.0, 0.0, 1.0;
  return J;
}

SE2::Jacobian SE2::JrInv(const Tangent& xi) { return JlInv(-xi); }

bool SE2::IsApprox(const SE2& other, double tol) const {
  return rotation_.IsApprox(other.rotation_, tol) &&
         (translation_ - other.translation_).cwiseAbs().maxCoeff() <= tol;
}

// ---------------------------------------------------------------------------------------
// SO3
// ---------------------------------------------------------------------------------------

SO3::SO3(const Eigen::Quaterniond& q) : q_(NormalizedOrIdentity(q)) {}

SO3::SO3(const Eigen::Matrix3d& R) : q_(NormalizedOrIdentity(Eigen::Quaterniond(R))) {}

SO3 SO3::Exp(const Eigen::Vector3d& phi) {
  // q = (cos(theta/2), sin(theta/2) phi / theta), sin(theta/2)/theta = sinc(theta/2) / 2.
  const double theta = SafeNorm(phi);
  const double half = 0.5 * theta;
  const double k = 0.5 * SinXOverX(half);
  return SO3(Eigen::Quaterniond(std::cos(half), k * phi.x(), k * phi.y(), k * phi.z()), UnitTag{});
}

Eigen::Vector3d SO3::Log() const {
  // q and -q are the same rotation; w >= 0 selects the angle in [0, pi].
  double w = q_.w();
  Eigen::Vector3d v = q_.vec();
  if (w < 0.0) {
    w = -w;
    v = -v;
  }
  const double n = SafeNorm(v);
  double scale;  // theta / n = 2 atan2(n, w) / n
  if (n < 1e-5) {
    // 2 atan(r) / n = (2 / w) (1 - r^2/3 + r^4/5 - ...), r = n / w, and w ~= 1 here:
    // truncation error < r^6 / 7 < 2e-31.
    const double r2 = (n / w) * (n / w);
    scale = (2.0 / w) * (1.0 - r2 * (1.0 / 3.0 - r2 / 5.0));
  } else {
    scale = 2.0 * std::atan2(n, w) / n;
  }
  return scale * v;
}

SO3 SO3::Inverse() const { return SO3(q_.conjugate(), UnitTag{}); }

SO3 SO3::operator*(const SO3& other) const {
  Eigen::Quaterniond q = q_ * other.q_;
  q.coeffs() *= 0.5 * (3.0 - q.coeffs().squaredNorm());  // first-order re-normalization
  return SO3(q, UnitTag{});
}

Eigen::Vector3d SO3::Act(const Eigen::Vector3d& p) const { return q_ * p; }

Eigen::Matrix3d SO3::Matrix() const { return q_.toRotationMatrix(); }

Eigen::Matrix3d SO3::Hat(const Eigen::Vector3d& phi) {
  Eigen::Matrix3d M;
  M << 0.0, -phi.z(), phi.y(),  //
      phi.z(), 0.0, -phi.x(),   //
      -phi.y(), phi.x(), 0.0;
  return M;
}

Eigen::Vector3d SO3::Vee(const Eigen::Matrix3d& M) {
  return 0.5 * Eigen::Vector3d(M(2, 1) - M(1, 2), M(0, 2) - M(2, 0), M(1, 0) - M(0, 1));
}

Eigen::Matrix3d SO3::Jl(const Eigen::Vector3d& phi) {
  // Jl = I + ((1 - cos theta)/theta) [a]x + (1 - sin theta/theta) [a]x^2, a = phi/theta:
  // Sola 2018, eq. (145) with [phi]x = theta [a]x; Barfoot 2017's axis form
  // (sin/theta) I + (1 - sin/theta) a a^T + ((1 - cos)/theta) [a]x is the same matrix.
  const double theta = SafeNorm(phi);
  if (theta == 0.0) return Eigen::Matrix3d::Identity();
  const Eigen::Vector3d a = phi / theta;
  return Eigen::Matrix3d::Identity() + (theta * OneMinusCosOverX2(theta)) * Hat(a) +
         OneMinusSinXOverX(theta) * HatSquared(a);
}

Eigen::Matrix3d SO3::Jr(const Eigen::Vector3d& phi) { return Jl(-phi); }  // Sola eq. (143)

Eigen::Matrix3d SO3::JlInv(const Eigen::Vector3d& phi) {
  // JlInv = I - [phi]x / 2 + (1 - (theta/2) cot(theta/2)) [a]x^2. Sola 2018, eq. (146);
  // Barfoot 2017, Sec. 7.1 (inverse SO(3) Jacobian, axis form).
  const double theta = SafeNorm(phi);
  if (theta == 0.0) return Eigen::Matrix3d::Identity();
  const Eigen::Vector3d a = phi / theta;
  return Eigen::Matrix3d::Identity() - 0.5 * Hat(phi) +
         OneMinusHalfXCotHalfX(theta) * HatSquared(a);
}

Eigen::Matrix3d SO3::JrInv(const Eigen::Vector3d& phi) { return JlInv(-phi); }  // eq. (144)

double SO3::angle() const { return 2.0 * std::atan2(SafeNorm(q_.vec()), std::abs(q_.w())); }

bool SO3::IsApprox(const SO3& other, double tol) const {
  return (Matrix() - other.Matrix()).cwiseAbs().maxCoeff() <= tol;
}

// ---------------------------------------------------------------------------------------
// SE3
// ---------------------------------------------------------------------------------------

SE3::SE3(const SO3& rotation, const Eigen::Vector3d& translation)
    : rotation_(rotation), translation_(translation) {}

SE3::SE3(const Eigen::Quaterniond& q, const Eigen::Vector3d& translation)
    : rotation_(q), translation_(translation) {}

SE3 SE3::FromMatrix(const Eigen::Matrix4d& T) {
  return SE3(SO3(Eigen::Matrix3d(T.topLeftCorner<3, 3>())), T.topRightCorner<3, 1>());
}

SE3 SE3::Exp(const Tangent& xi) {
  // T = [Exp(phi), J(phi) rho; 0, 1]. Barfoot 2017, Sec. 7.1 (SE(3) exponential map).
  const Eigen::Vector3d rho = xi.head<3>();
  const Eigen::Vector3d phi = xi.tail<3>();
  return SE3(SO3::Exp(phi), SO3::Jl(phi) * rho);
}

SE3::Tangent SE3::Log() const {
  // phi = Log(R), rho = J(phi)^-1 t. Barfoot 2017, Sec. 7.1 (SE(3) logarithmic map).
  const Eigen::Vector3d phi = rotation_.Log();
  Tangent xi;
  xi.head<3>() = SO3::JlInv(phi) * translation_;
  xi.tail<3>() = phi;
  return xi;
}

SE3 SE3::Inverse() const {
  const SO3 r_inv = rotation_.Inverse();
  return SE3(r_inv, -(r_inv * translation_));
}

SE3 SE3::operator*(const SE3& other) const {
  return SE3(rotation_ * other.rotation_, rotation_ * other.translation_ + translation_);
}

Eigen::Vector3d SE3::Act(const Eigen::Vector3d& p) const { return rotation_ * p + translation_; }

Eigen::Matrix4d SE3::Matrix() const {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = rotation_.Matrix();
  T.topRightCorner<3, 1>() = translation_;
  return T;
}

SE3::Jacobian SE3::Adjoint() const {
  // Ad = [R, [t]x R; 0, R] for xi = (rho; phi). Barfoot 2017, Sec. 7.1 (adjoint of SE(3)).
  const Eigen::Matrix3d R = rotation_.Matrix();
  Jacobian ad;
  ad.topLeftCorner<3, 3>() = R;
  ad.topRightCorner<3, 3>() = SO3::Hat(translation_) * R;
  ad.bottomLeftCorner<3, 3>().setZero();
  ad.bottomRightCorner<3, 3>() = R;
  return ad;
}

Eigen::Matrix4d SE3::Hat(const Tangent& xi) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  M.topLeftCorner<3, 3>() = SO3::Hat(xi.tail<3>());
  M.topRightCorner<3, 1>() = xi.head<3>();
  return M;
}

SE3::Tangent SE3::Vee(const Eigen::Matrix4d& M) {
  Tangent xi;
  xi.head<3>() = M.topRightCorner<3, 1>();
  xi.tail<3>() = SO3::Vee(M.topLeftCorner<3, 3>());
  return xi;
}

Eigen::Matrix3d SE3::QLeft(const Eigen::Vector3d& rho, const Eigen::Vector3d& phi) {
  // Barfoot 2017, Sec. 7.1 (SE(3) left Jacobian, Q block); Barfoot & Furgale 2014. With
  // F = [phi]x = theta A, A = [a]x, each power of theta is folded into its coefficient:
  //   Q = P/2 + e1 (A P + P A) + e2 A P A + e3 (A A P + P A A - 3 A P A)
  //       + e4 (A P A A + A A P A),
  //   e1 = (theta - sin)/theta^2, e2 = (theta - sin)/theta,
  //   e3 = (theta^2 + 2 cos - 2)/(2 theta^2), e4 = (2 theta - 3 sin + theta cos)/(2 theta^2).
  const Eigen::Matrix3d P = SO3::Hat(rho);
  const double theta = SafeNorm(phi);
  if (theta == 0.0) return 0.5 * P;
  const Eigen::Matrix3d A = SO3::Hat(phi / theta);
  const Eigen::Matrix3d AP = A * P;
  const Eigen::Matrix3d PA = P * A;
  const Eigen::Matrix3d APA = AP * A;
  const Eigen::Matrix3d AAP = A * AP;
  const Eigen::Matrix3d PAA = PA * A;
  const Eigen::Matrix3d APAA = APA * A;
  const Eigen::Matrix3d AAPA = A * APA;
  const double e1 = XMinusSinOverX2(theta);
  const double e2 = OneMinusSinXOverX(theta);
  const double e3 = HalfMinusOneMinusCosOverX2(theta);
  const double e4 = SE3QFourthCoefficient(theta);
  return 0.5 * P + e1 * (AP + PA) + e2 * APA + e3 * (AAP + PAA - 3.0 * APA) + e4 * (APAA + AAPA);
}

SE3::Jacobian SE3::Jl(const Tangent& xi) {
  const Eigen::Vector3d rho = xi.head<3>();
  const Eigen::Vector3d phi = xi.tail<3>();
  const Eigen::Matrix3d J = SO3::Jl(phi);
  Jacobian out;
  out.topLeftCorner<3, 3>() = J;
  out.topRightCorner<3, 3>() = QLeft(rho, phi);
  out.bottomLeftCorner<3, 3>().setZero();
  out.bottomRightCorner<3, 3>() = J;
  return out;
}

SE3::Jacobian SE3::Jr(const Tangent& xi) { return Jl(-xi); }

SE3::Jacobian SE3::JlInv(const Tangent& xi) {
  // [J, Q; 0, J]^-1 = [J^-1, -J^-1 Q J^-1; 0, J^-1].
  const Eigen::Vector3d rho = xi.head<3>();
  const Eigen::Vector3d phi = xi.tail<3>();
  const Eigen::Matrix3d J_inv = SO3::JlInv(phi);
  Jacobian out;
  out.topLeftCorner<3, 3>() = J_inv;
  out.topRightCorner<3, 3>() = -J_inv * QLeft(rho, phi) * J_inv;
  out.bottomLeftCorner<3, 3>().setZero();
  out.bottomRightCorner<3, 3>() = J_inv;
  return out;
}

SE3::Jacobian SE3::JrInv(const Tangent& xi) { return JlInv(-xi); }

bool SE3::IsApprox(const SE3& other, double tol) const {
  return rotation_.IsApprox(other.rotation_, tol) &&
         (translation_ - other.translation_).cwiseAbs().maxCoeff() <= tol;
}

}  // namespace strnav::opt
