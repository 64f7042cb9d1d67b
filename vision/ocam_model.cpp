#include "vision/ocam_model.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace glint::vision {

OcamParseError::OcamParseError(const std::string& source, int line, const std::string& reason)
    : std::runtime_error(source + ":" + std::to_string(line) + ": " + reason),
      line_(line),
      reason_(reason) {}

namespace {

struct NumericLine {
  int line = 0;
  std::vector<std::string> tokens;
};

// Full-token strtod: "1.5x" or "nan" is not a number here.
bool parseDouble(const std::string& tok, double& out) {
  if (tok.empty()) return false;
  errno = 0;
  char* end = nullptr;
  out = std::strtod(tok.c_str(), &end);
  return end == tok.c_str() + tok.size() && errno != ERANGE && std::isfinite(out);
}

// The five numeric lines, in file order; '#' lines and blank lines are skipped.
class LineReader {
 public:
  LineReader(std::istream& in, std::string source) : in_(in), source_(std::move(source)) {}

  NumericLine next(const char* what) {
    std::string text;
    while (std::getline(in_, text)) {
      ++line_;
      if (!text.empty() && text.back() == '\r') text.pop_back();
      std::istringstream ss(text);
      NumericLine nl;
      nl.line = line_;
      for (std::string tok; ss >> tok;) nl.tokens.push_back(tok);
      if (nl.tokens.empty() || nl.tokens.front()[0] == '#') continue;
      return nl;
    }
    throw OcamParseError(source_, line_ + 1, std::string("missing line: ") + what);
  }

  // Anything numeric after the fifth line is a sign of a wrong or truncated-and-joined file.
  void expectEnd() {
    std::string text;
    while (std::getline(in_, text)) {
      ++line_;
      std::istringstream ss(text);
      std::string tok;
      if ((ss >> tok) && tok[0] != '#') fail(line_, "unexpected data after the image size");
    }
  }

  [[noreturn]] void fail(int line, const std::string& reason) const {
    throw OcamParseError(source_, line, reason);
  }

  std::vector<double> numbers(const NumericLine& nl, const char* what) const {
    std::vector<double> v;
    v.reserve(nl.tokens.size());
    for (std::size_t i = 0; i < nl.tokens.size(); ++i) {
      double x;
      if (!parseDouble(nl.tokens[i], x))
        fail(nl.line, std::string(what) + ": value " + std::to_string(i + 1) + " '" +
                          nl.tokens[i] + "' is not a finite number");
      v.push_back(x);
    }
    return v;
  }

  // "N c0 .. cN-1": the count, then exactly that many coefficients.
  std::vector<double> counted(const NumericLine& nl, const char* what) const {
    const std::vector<double> v = numbers(nl, what);
    const double n = v.front();
    if (n != std::floor(n) || n < 1 || n > 64)
      fail(nl.line, std::string(what) + ": count '" + nl.tokens.front() +
                        "' is not an integer in 1..64");
    const std::size_t count = static_cast<std::size_t>(n);
    if (v.size() - 1 != count)
      fail(nl.line, std::string(what) + ": expected " + std::to_string(count) +
                        " coefficients, found " + std::to_string(v.size() - 1));
    return {v.begin() + 1, v.end()};
  }

  std::vector<double> fixed(const NumericLine& nl, std::size_t count, const char* what) const {
    const std::vector<double> v = numbers(nl, what);
    if (v.size() != count)
      fail(nl.line, std::string(what) + ": expected " + std::to_string(count) + " values, found " +
                        std::to_string(v.size()));
    return v;
  }

 private:
  std::istream& in_;
  std::string source_;
  int line_ = 0;
};

double horner(const std::vector<double>& coeffs, double x) {
  double acc = 0.0;
  for (auto it = coeffs.rbegin(); it != coeffs.rend(); ++it) acc = acc * x + *it;
  return acc;
}

}  // namespace

OcamModel OcamModel::parse(std::istream& in, const std::string& source) {
  LineReader r(in, source);
  OcamModel m;

  const NumericLine l1 = r.next("forward polynomial");
  m.pol_ = r.counted(l1, "forward polynomial");
  // a0 < 0 puts the optical axis along -Z, which the frame conventions below rely on.
  if (!(m.pol_.front() < 0.0)) r.fail(l1.line, "forward polynomial: a0 must be negative");

  const NumericLine l2 = r.next("inverse polynomial");
  m.invpol_ = r.counted(l2, "inverse polynomial");

  const NumericLine l3 = r.next("image centre");
  const auto centre = r.fixed(l3, 2, "image centre (row col)");
  m.xc_ = centre[0];
  m.yc_ = centre[1];

  const NumericLine l4 = r.next("affine parameters");
  const auto aff = r.fixed(l4, 3, "affine parameters (c d e)");
  m.c_ = aff[0];
  m.d_ = aff[1];
  m.e_ = aff[2];
  const double det = m.c_ - m.d_ * m.e_;
  if (std::abs(det) < 1e-9) r.fail(l4.line, "affine parameters: c - d*e is zero");
  m.inv_det_ = 1.0 / det;

  const NumericLine l5 = r.next("image size");
  const auto size = r.fixed(l5, 2, "image size (height width)");
  for (double s : size)
    if (s != std::floor(s) || s < 1 || s > 1e5)
      r.fail(l5.line, "image size: height and width must be positive integers");
  m.height_ = static_cast<int>(size[0]);
  m.width_ = static_cast<int>(size[1]);

  r.expectEnd();
  return m;
}

OcamModel OcamModel::parseString(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  return parse(in, source);
}

OcamModel OcamModel::fromFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open calibration file '" + path + "'");
  return parse(in, path);
}

Eigen::Vector3d OcamModel::cam2world(double row_px, double col_px) const {
  const double du = row_px - xc_;
  const double dv = col_px - yc_;
  const double u = inv_det_ * (du - d_ * dv);
  const double v = inv_det_ * (-e_ * du + c_ * dv);
  const double rho = std::sqrt(u * u + v * v);
  const double z = horner(pol_, rho);
  return Eigen::Vector3d(u, v, z).normalized();
}

Eigen::Vector2d OcamModel::world2cam(const Eigen::Vector3d& dir) const {
  const double n = std::hypot(dir.x(), dir.y());
  if (n == 0.0) return {xc_, yc_};
  const double theta = std::atan(dir.z() / n);
  const double rho = horner(invpol_, theta);
  const double u = dir.x() * rho / n;
  const double v = dir.y() * rho / n;
  return {c_ * u + d_ * v + xc_, e_ * u + v + yc_};
}

}  // namespace glint::vision
