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

inline double dist(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s);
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
