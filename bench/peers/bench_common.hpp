// Shared plumbing for the peer benchmark programs: reading a FORMAT.md
// workload document, timing a query set, writing the FORMAT.md output shape.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace peerbench {

using json = nlohmann::json;

// A curve as the document gives it, reduced to what both peers need:
// degree, full (clamped) knot vector, control points, weights.
struct CurveData {
  int dim = 0;
  int degree = 0;
  std::vector<double> knots;               // size = n_points + degree + 1
  std::vector<std::vector<double>> points; // [n][dim]
  std::vector<double> weights;             // [n]
  bool bezier = true;
  double t0 = 0.0, t1 = 1.0;               // parameter range
};

struct Shape {
  std::string type;
  json raw;
};

struct Doc {
  json j;
  double tolerance = 0.0;
  std::map<std::string, Shape> shapes;
  std::vector<json> queries;
};

inline std::vector<double> vec(const json& a) {
  std::vector<double> v;
  for (auto& x : a) v.push_back(x.get<double>());
  return v;
}

inline double bbox_diagonal(const json& shapes) {
  std::vector<double> lo, hi;
  std::function<void(const json&)> walk = [&](const json& p) {
    if (p.is_array() && !p.empty() && p[0].is_number()) {
      if (lo.empty()) { lo.assign(p.size(), 1e300); hi.assign(p.size(), -1e300); }
      for (size_t i = 0; i < p.size() && i < lo.size(); ++i) {
        lo[i] = std::min(lo[i], p[i].get<double>());
        hi[i] = std::max(hi[i], p[i].get<double>());
      }
    } else if (p.is_array()) {
      for (auto& q : p) walk(q);
    }
  };
  for (auto& [name, s] : shapes.items()) {
    for (const char* k : {"points", "at", "center", "from", "to", "origin", "vertices"})
      if (s.contains(k)) walk(s[k]);
  }
  double d2 = 0;
  for (size_t i = 0; i < lo.size(); ++i) d2 += (hi[i] - lo[i]) * (hi[i] - lo[i]);
  return std::sqrt(d2);
}

inline Doc load_doc(const std::string& path) {
  std::ifstream f(path);
  if (!f) { std::cerr << "cannot open " << path << "\n"; std::exit(2); }
  Doc d;
  f >> d.j;
  for (auto& [name, s] : d.j["shapes"].items()) d.shapes[name] = Shape{s["type"].get<std::string>(), s};
  for (auto& q : d.j["queries"]) d.queries.push_back(q);
  d.tolerance = d.j.contains("tolerance") ? d.j["tolerance"].get<double>()
                                          : 1e-9 * bbox_diagonal(d.j["shapes"]);
  return d;
}

// bezier_curve or nurbs_curve -> CurveData (Bézier gets the clamped knot
// vector [0]*(n+1) + [1]*(n+1)).
inline bool curve_data(const Shape& s, CurveData& c) {
  const json& r = s.raw;
  if (s.type != "bezier_curve" && s.type != "nurbs_curve") return false;
  for (auto& p : r["points"]) c.points.push_back(vec(p));
  c.dim = (int)c.points[0].size();
  size_t n = c.points.size();
  if (r.contains("weights")) c.weights = vec(r["weights"]);
  else c.weights.assign(n, 1.0);
  if (s.type == "bezier_curve") {
    c.bezier = true;
    c.degree = (int)n - 1;
    c.knots.assign(n, 0.0);
    c.knots.insert(c.knots.end(), n, 1.0);
  } else {
    c.bezier = false;
    c.degree = r["degree"].get<int>();
    c.knots = vec(r["knots"]);
  }
  c.t0 = c.knots[c.degree];
  c.t1 = c.knots[c.knots.size() - 1 - c.degree];
  return true;
}

// Evaluate with de Boor in homogeneous coordinates (used for end points and
// for reporting points where a peer gives only a parameter).
inline std::vector<double> eval(const CurveData& c, double t) {
  int p = c.degree;
  int n = (int)c.points.size();
  int k = p;
  while (k < n - 1 && t >= c.knots[k + 1]) ++k;
  std::vector<std::vector<double>> d(p + 1, std::vector<double>(c.dim + 1));
  for (int j = 0; j <= p; ++j) {
    int i = k - p + j;
    for (int a = 0; a < c.dim; ++a) d[j][a] = c.points[i][a] * c.weights[i];
    d[j][c.dim] = c.weights[i];
  }
  for (int r = 1; r <= p; ++r)
    for (int j = p; j >= r; --j) {
      int i = k - p + j;
      double den = c.knots[i + p - r + 1] - c.knots[i];
      double al = den == 0 ? 0 : (t - c.knots[i]) / den;
      for (int a = 0; a <= c.dim; ++a) d[j][a] = (1 - al) * d[j - 1][a] + al * d[j][a];
    }
  std::vector<double> out(c.dim);
  for (int a = 0; a < c.dim; ++a) out[a] = d[p][a] / d[p][c.dim];
  return out;
}

// A surface as the document gives it (bezier_surface or nurbs_surface):
// degrees, full (clamped) knot vectors, control net points[i][j] (i runs with
// u), weights[i][j]. A Bézier patch gets the knots [0]*(m+1) + [1]*(m+1).
struct SurfData {
  int deg_u = 0, deg_v = 0;
  std::vector<double> knots_u, knots_v;
  std::vector<std::vector<std::vector<double>>> points;  // [nu][nv][3]
  std::vector<std::vector<double>> weights;              // [nu][nv]
  bool bezier = true;
  double u0 = 0, u1 = 1, v0 = 0, v1 = 1;
  int nu() const { return (int)points.size(); }
  int nv() const { return (int)points[0].size(); }
};

inline bool surface_data(const Shape& s, SurfData& S) {
  const json& r = s.raw;
  if (s.type != "bezier_surface" && s.type != "nurbs_surface") return false;
  for (auto& row : r["points"]) {
    std::vector<std::vector<double>> pr;
    for (auto& p : row) pr.push_back(vec(p));
    S.points.push_back(pr);
  }
  int nu = S.nu(), nv = S.nv();
  if (r.contains("weights")) for (auto& row : r["weights"]) S.weights.push_back(vec(row));
  else S.weights.assign(nu, std::vector<double>(nv, 1.0));
  if (s.type == "bezier_surface") {
    S.bezier = true;
    S.deg_u = nu - 1; S.deg_v = nv - 1;
    S.knots_u.assign(nu, 0.0); S.knots_u.insert(S.knots_u.end(), nu, 1.0);
    S.knots_v.assign(nv, 0.0); S.knots_v.insert(S.knots_v.end(), nv, 1.0);
  } else {
    S.bezier = false;
    S.deg_u = r["degree_u"].get<int>(); S.deg_v = r["degree_v"].get<int>();
    S.knots_u = vec(r["knots_u"]); S.knots_v = vec(r["knots_v"]);
  }
  S.u0 = S.knots_u[S.deg_u]; S.u1 = S.knots_u[S.knots_u.size() - 1 - S.deg_u];
  S.v0 = S.knots_v[S.deg_v]; S.v1 = S.knots_v[S.knots_v.size() - 1 - S.deg_v];
  return true;
}

// Evaluate a surface point (for reporting points where a peer gives only
// parameters): de Boor in v on each row of the net, then in u.
inline std::vector<double> eval_surf(const SurfData& S, double u, double v) {
  CurveData col;
  col.dim = 4; col.degree = S.deg_u; col.knots = S.knots_u;
  for (int i = 0; i < S.nu(); ++i) {
    CurveData row;
    row.dim = 4; row.degree = S.deg_v; row.knots = S.knots_v;
    for (int j = 0; j < S.nv(); ++j) {
      double w = S.weights[i][j];
      row.points.push_back({S.points[i][j][0] * w, S.points[i][j][1] * w, S.points[i][j][2] * w, w});
      row.weights.push_back(1.0);
    }
    col.points.push_back(eval(row, v));  // homogeneous, unit weights: plain de Boor
    col.weights.push_back(1.0);
  }
  std::vector<double> h = eval(col, u);
  return {h[0] / h[3], h[1] / h[3], h[2] / h[3]};
}

// The other shape of a surface distance query: a point (W3, W4) or a ball
// (W5: the peers answer the point distance to the center, minus the radius).
struct Target {
  bool ok = false;
  std::vector<double> p;
  double radius = 0;  // 0 for a point
  bool ball = false;
};

inline Target target_of(const Shape& s) {
  Target t;
  if (s.type == "point") { t.p = vec(s.raw["at"]); t.ok = t.p.size() == 3; }
  else if (s.type == "sphere") {
    t.p = vec(s.raw["center"]); t.radius = s.raw["radius"].get<double>();
    t.ball = true; t.ok = t.p.size() == 3;
  }
  return t;
}

inline double dist(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s);
}

// Result fields of a surface distance query, from the distance of the point
// (the ball's center) to the surface and its foot (u, v), FORMAT.md style.
inline json surface_distance_fields(const SurfData& S, const Target& t, double d, double u,
                                    double v, double tolerance) {
  json o;
  std::vector<double> a = eval_surf(S, u, v);
  double gap = d - t.radius;
  o["distance"] = std::max(0.0, gap);
  o["intersects"] = gap <= tolerance;
  if (t.ball) o["signed_distance"] = gap;
  if (gap > 0) {
    o["closest"]["a"]["param"] = {u, v};
    o["closest"]["a"]["point"] = a;
    std::vector<double> b = t.p;
    if (t.ball && d > 0)
      for (int k = 0; k < 3; ++k) b[k] = t.p[k] + (a[k] - t.p[k]) * t.radius / d;
    o["closest"]["b"]["point"] = b;
  }
  return o;
}

struct Options {
  std::string path;
  int repeat = 5;
  std::string variant;
  double tol = -1;  // < 0: use the document tolerance / peer default
  std::map<std::string, std::string> extra;
};

inline Options parse_args(int argc, char** argv, const char* usage) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) { std::cerr << usage; std::exit(2); }
      return argv[++i];
    };
    if (a == "--repeat") o.repeat = std::max(1, std::atoi(next().c_str()));
    else if (a == "--variant") o.variant = next();
    else if (a == "--tol") o.tol = std::atof(next().c_str());
    else if (a == "-h" || a == "--help") { std::cout << usage; std::exit(0); }
    else if (a.rfind("--", 0) == 0) { std::cerr << "unknown flag " << a << "\n" << usage; std::exit(2); }
    else o.path = a;
  }
  if (o.path.empty()) { std::cerr << usage; std::exit(2); }
  return o;
}

// After the warm-up, runs `compute(i)` (the timed part: it stores its answer in the caller's
// storage) for every query, `repeat` times over the whole set; then `emit(i)`
// (untimed) turns the answer of the last pass into result fields. Each result
// gets stats.micros = the median over the repeats.
inline json run_all(const Doc& d, int repeat, const std::string& peer,
                    const std::function<void(size_t)>& compute,
                    const std::function<json(size_t)>& emit) {
  size_t nq = d.queries.size();
  std::vector<std::vector<double>> times(nq);
  // Untimed warm-up passes (at least one, at least 0.3 s): a freshly woken
  // vCPU and cold caches otherwise make a whole run read slow.
  auto w0 = std::chrono::steady_clock::now();
  do {
    for (size_t i = 0; i < nq; ++i) compute(i);
  } while (std::chrono::steady_clock::now() - w0 < std::chrono::milliseconds(300));
  for (int r = 0; r < repeat; ++r) {
    for (size_t i = 0; i < nq; ++i) {
      auto t0 = std::chrono::steady_clock::now();
      compute(i);
      auto t1 = std::chrono::steady_clock::now();
      times[i].push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    }
  }
  json results = json::array();
  for (size_t i = 0; i < nq; ++i) {
    auto& t = times[i];
    std::sort(t.begin(), t.end());
    double med = t.size() % 2 ? t[t.size() / 2] : 0.5 * (t[t.size() / 2 - 1] + t[t.size() / 2]);
    json o;
    o["id"] = d.queries[i]["id"];
    o["op"] = d.queries[i]["op"];
    json r = emit(i);
    for (auto& [k, v] : r.items()) o[k] = v;
    if (!o.contains("stats")) o["stats"] = json::object();
    o["stats"]["micros"] = med;
    results.push_back(o);
  }
  json doc;
  doc["version"] = 1;
  doc["peer"] = peer;
  doc["repeat"] = repeat;
  doc["results"] = results;
  return doc;
}

}  // namespace peerbench
