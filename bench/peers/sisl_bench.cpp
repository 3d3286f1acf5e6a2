// SISL peer for the bezclip benchmark workloads.
//
//   sisl_bench FILE [--repeat N] [--tol T]
//
// Curves become SISL B-spline curves: newCurve(n, order, knots, coef,
// ikind = 2 (rational B-spline), dim, icopy = 1) with homogeneous coefficients
// (w*x, w*y[, w*z], w) and the clamped knot vector [0]*(n+1) + [1]*(n+1) for a
// Bézier of degree n (a nurbs_curve keeps its own knots).
//
// distance (curve a, point b): s1953 (all closest points and closest
//   intervals of the curve to the point), then the global minimum over those
//   candidates and the two end points, each evaluated with s1221.
// intersect (2D curve a, disk b): s1371 with idim = 2 (curve / circle), every
//   single intersection parameter, and one point (the middle, tangent: true)
//   per intersection curve (a stretch lying on the circle within aepsge).
//
// aepsge (geometry resolution) = --tol or the document tolerance;
// aepsco (computational resolution) = 1e-15. Curves are built once, outside
// the timing.

#include "bench_common.hpp"

extern "C" {
#include <sisl.h>
}

using namespace peerbench;

static const char* USAGE = "usage: sisl_bench FILE [--repeat N] [--tol T]\n";

struct Answer {
  bool ok = false;
  std::string error;
  double distance = 0, param = 0;
  std::vector<std::pair<double, bool>> params;
  int candidates = 0;
};

static SISLCurve* make_sisl(const CurveData& c) {
  int n = (int)c.points.size();
  int kd = c.dim + 1;
  std::vector<double> coef(n * kd);
  for (int i = 0; i < n; ++i) {
    for (int a = 0; a < c.dim; ++a) coef[i * kd + a] = c.points[i][a] * c.weights[i];
    coef[i * kd + c.dim] = c.weights[i];
  }
  std::vector<double> knots = c.knots;
  // icopy = 1: SISL copies the arrays and owns its copies (freed by freeCurve).
  return newCurve(n, c.degree + 1, knots.data(), coef.data(), 2, c.dim, 1);
}

int main(int argc, char** argv) {
  Options opt = parse_args(argc, argv, USAGE);
  Doc d = load_doc(opt.path);
  double aepsge = opt.tol > 0 ? opt.tol : d.tolerance;
  const double aepsco = 1e-15;

  std::map<std::string, CurveData> cdata;
  std::map<std::string, SISLCurve*> sc;
  for (auto& q : d.queries) {
    std::string a = q["a"];
    if (cdata.count(a) || !d.shapes.count(a)) continue;
    CurveData c;
    if (!curve_data(d.shapes[a], c)) continue;
    SISLCurve* s = make_sisl(c);
    if (!s) { std::cerr << "newCurve failed for " << a << "\n"; return 1; }
    cdata[a] = c;
    sc[a] = s;
  }

  size_t nq = d.queries.size();
  std::vector<Answer> ans(nq);

  auto compute = [&](size_t i) {
    const json& q = d.queries[i];
    Answer& r = ans[i];
    r = Answer();
    std::string op = q["op"], a = q["a"], b = q["b"];
    if (!cdata.count(a) || !d.shapes.count(b)) { r.error = "unsupported shapes"; return; }
    const CurveData& c = cdata[a];
    SISLCurve* cv = sc[a];
    const Shape& sb = d.shapes.at(b);
    int jpt = 0, jcrv = 0, stat = 0;
    double* gpar = nullptr;
    SISLIntcurve** wcurve = nullptr;

    if (op == "distance" && sb.type == "point") {
      std::vector<double> P = vec(sb.raw["at"]);
      if ((int)P.size() != c.dim) { r.error = "dimension"; return; }
      s1953(cv, P.data(), c.dim, aepsco, aepsge, &jpt, &gpar, &jcrv, &wcurve, &stat);
      if (stat < 0) {
        r.error = "s1953 status " + std::to_string(stat);
      } else {
        double best = std::numeric_limits<double>::infinity(), bestt = c.t0;
        double der[4];
        int ileft = 0;
        auto consider = [&](double t) {
          int st = 0;
          s1221(cv, 0, t, &ileft, der, &st);
          if (st < 0) return;
          double s = 0;
          for (int k = 0; k < c.dim; ++k) s += (der[k] - P[k]) * (der[k] - P[k]);
          if (s < best) { best = s; bestt = t; }
          r.candidates++;
        };
        for (int k = 0; k < jpt; ++k) consider(gpar[k]);
        for (int k = 0; k < jcrv; ++k) {
          SISLIntcurve* ic = wcurve[k];
          if (ic && ic->ipoint > 0) {
            consider(ic->epar1[0]);
            consider(ic->epar1[ic->ipoint - 1]);
          }
        }
        consider(c.t0);
        consider(c.t1);
        r.ok = std::isfinite(best);
        r.distance = std::sqrt(best);
        r.param = bestt;
        r.candidates -= 2;  // count only SISL's own candidates
      }
    } else if (op == "intersect" && sb.type == "sphere") {
      std::vector<double> ctr = vec(sb.raw["center"]);
      double rad = sb.raw["radius"].get<double>();
      if ((int)ctr.size() != c.dim) { r.error = "dimension"; return; }
      s1371(cv, ctr.data(), rad, c.dim, aepsco, aepsge, &jpt, &gpar, &jcrv, &wcurve, &stat);
      if (stat < 0) {
        r.error = "s1371 status " + std::to_string(stat);
      } else {
        for (int k = 0; k < jpt; ++k) r.params.push_back({gpar[k], false});
        for (int k = 0; k < jcrv; ++k) {
          SISLIntcurve* ic = wcurve[k];
          if (ic && ic->ipoint > 0)
            r.params.push_back({0.5 * (ic->epar1[0] + ic->epar1[ic->ipoint - 1]), true});
        }
        std::sort(r.params.begin(), r.params.end());
        r.candidates = jpt + jcrv;
        r.ok = true;
      }
    } else {
      r.error = "unsupported query";
    }
    if (gpar) free(gpar);
    if (wcurve) freeIntcrvlist(wcurve, jcrv);
  };

  auto emit = [&](size_t i) -> json {
    const Answer& r = ans[i];
    const json& q = d.queries[i];
    json o;
    if (!r.ok) { o["error"] = r.error; return o; }
    const CurveData& c = cdata[q["a"].get<std::string>()];
    if (q["op"] == "distance") {
      o["distance"] = r.distance;
      o["intersects"] = r.distance <= d.tolerance;
      o["closest"]["a"]["param"] = {r.param};
      o["closest"]["a"]["point"] = eval(c, r.param);
    } else {
      json pts = json::array();
      for (auto& [t, tan] : r.params) {
        json p;
        p["param"] = {t};
        p["point"] = eval(c, t);
        if (tan) p["tangent"] = true;
        pts.push_back(p);
      }
      o["points"] = pts;
    }
    o["stats"]["candidates"] = r.candidates;
    return o;
  };

  bool has_intersect = false;
  for (auto& q : d.queries) has_intersect |= q["op"] == "intersect";
  json out = run_all(d, opt.repeat, std::string("sisl-") + SISL_PKG_VERSION + (has_intersect ? "-s1371" : "-s1953"),
                     compute, emit);
  out["aepsge"] = aepsge;
  std::cout << out.dump() << "\n";
  for (auto& [k, s] : sc) freeCurve(s);
  return 0;
}
