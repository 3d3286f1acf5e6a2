// SISL peer for the bezclip benchmark workloads.
//
//   sisl_bench FILE [--variant plain|bounds] [--repeat N] [--tol T]
//
// Curves become SISL B-spline curves: newCurve(n, order, knots, coef,
// ikind = 2 (rational B-spline), dim, icopy = 1) with homogeneous coefficients
// (w*x, w*y[, w*z], w) and the clamped knot vector [0]*(n+1) + [1]*(n+1) for a
// Bézier of degree n (a nurbs_curve keeps its own knots).
//
// distance (curve a, point b): s1953 (all closest points and closest
//   intervals of the curve to the point), then the global minimum over those
//   candidates and the two end points, each evaluated with s1221.
// distance (surface a, point or ball b), W3 W4 W5: the surface becomes a SISL
//   surface: newSurf(nu, nv, order_u, order_v, knots_u, knots_v, coef,
//   ikind = 2 (rational), idim = 3, icopy = 1) with homogeneous coefficients
//   (w*x, w*y, w*z, w), u running fastest in coef. s1954 (all closest points
//   and closest curves of the surface to the point), each candidate
//   evaluated with s1421, the global minimum over them. For a ball: the
//   distance to its center minus the radius.
//   plain   (default) s1954's candidates only, plus the surface's four corners
//           (as the curve case adds its end points).
//   bounds  also the four boundary curves (s1439, picked once outside the
//           timing) each run through s1953 (the curve case's call).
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

static const char* USAGE = "usage: sisl_bench FILE [--variant plain|bounds] [--repeat N] [--tol T]\n";

struct Answer {
  bool ok = false;
  std::string error;
  double distance = 0, param = 0, u = 0, v = 0;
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

static SISLSurf* make_sisl_surf(const SurfData& S) {
  int nu = S.nu(), nv = S.nv();
  std::vector<double> coef(nu * nv * 4);
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      double* c = &coef[(j * nu + i) * 4];
      double w = S.weights[i][j];
      for (int a = 0; a < 3; ++a) c[a] = S.points[i][j][a] * w;
      c[3] = w;
    }
  std::vector<double> ku = S.knots_u, kv = S.knots_v;
  return newSurf(nu, nv, S.deg_u + 1, S.deg_v + 1, ku.data(), kv.data(), coef.data(), 2, 3, 1);
}

struct SislSurfPeer {
  SurfData S;
  SISLSurf* surf = nullptr;
  SISLCurve* bound[4] = {nullptr, nullptr, nullptr, nullptr};  // u = u0, u1 (in v); v = v0, v1 (in u)
};

int main(int argc, char** argv) {
  Options opt = parse_args(argc, argv, USAGE);
  if (opt.variant.empty()) opt.variant = "plain";
  if (opt.variant != "plain" && opt.variant != "bounds") { std::cerr << USAGE; return 2; }
  Doc d = load_doc(opt.path);
  double aepsge = opt.tol > 0 ? opt.tol : d.tolerance;
  const double aepsco = 1e-15;

  std::map<std::string, CurveData> cdata;
  std::map<std::string, SISLCurve*> sc;
  std::map<std::string, SislSurfPeer> ss;
  for (auto& q : d.queries) {
    std::string a = q["a"];
    if (cdata.count(a) || ss.count(a) || !d.shapes.count(a)) continue;
    SurfData S;
    if (surface_data(d.shapes[a], S)) {
      SislSurfPeer& sp = ss[a];
      sp.S = S;
      sp.surf = make_sisl_surf(S);
      if (!sp.surf) { std::cerr << "newSurf failed for " << a << "\n"; return 1; }
      if (opt.variant == "bounds") {
        const double par[4] = {S.u0, S.u1, S.v0, S.v1};
        for (int k = 0; k < 4; ++k) {
          int st = 0;
          // s1439 idirec 1: constant first parameter (a curve in v); 2: constant second.
          s1439(sp.surf, par[k], k < 2 ? 1 : 2, &sp.bound[k], &st);
          if (st < 0 || !sp.bound[k]) { std::cerr << "s1439 failed for " << a << "\n"; return 1; }
        }
      }
      continue;
    }
    CurveData c;
    if (!curve_data(d.shapes[a], c)) continue;
    SISLCurve* s = make_sisl(c);
    if (!s) { std::cerr << "newCurve failed for " << a << "\n"; return 1; }
    cdata[a] = c;
    sc[a] = s;
  }

  size_t nq = d.queries.size();
  std::vector<Answer> ans(nq);
  std::vector<Target> targets(nq);
  for (size_t i = 0; i < nq; ++i) {
    std::string b = d.queries[i]["b"];
    if (d.shapes.count(b)) targets[i] = target_of(d.shapes[b]);
  }

  auto compute = [&](size_t i) {
    const json& q = d.queries[i];
    Answer& r = ans[i];
    r = Answer();
    std::string op = q["op"], a = q["a"], b = q["b"];
    if (ss.count(a) && op == "distance") {
      const SislSurfPeer& sp = ss.at(a);
      const SurfData& S = sp.S;
      const Target& t = targets[i];
      if (!t.ok) { r.error = "unsupported shapes"; return; }
      double P[3] = {t.p[0], t.p[1], t.p[2]};
      int jpt = 0, jcrv = 0, stat = 0;
      double* gpar = nullptr;
      SISLIntcurve** wcurve = nullptr;
      s1954(sp.surf, P, 3, aepsco, aepsge, &jpt, &gpar, &jcrv, &wcurve, &stat);
      if (stat < 0) {
        r.error = "s1954 status " + std::to_string(stat);
      } else {
        double best = std::numeric_limits<double>::infinity();
        double der[3], nrm[3];
        int il1 = 0, il2 = 0;
        auto consider = [&](double u, double v) {
          int st = 0;
          double par[2] = {u, v};
          s1421(sp.surf, 0, par, &il1, &il2, der, nrm, &st);
          if (st < 0) return;
          double s2 = 0;
          for (int k = 0; k < 3; ++k) s2 += (der[k] - P[k]) * (der[k] - P[k]);
          if (s2 < best) { best = s2; r.u = u; r.v = v; }
        };
        for (int k = 0; k < jpt; ++k) consider(gpar[2 * k], gpar[2 * k + 1]);
        for (int k = 0; k < jcrv; ++k) {
          SISLIntcurve* ic = wcurve[k];
          if (ic && ic->ipoint > 0) {
            consider(ic->epar1[0], ic->epar1[1]);
            consider(ic->epar1[2 * (ic->ipoint - 1)], ic->epar1[2 * (ic->ipoint - 1) + 1]);
          }
        }
        r.candidates = jpt + jcrv;
        consider(S.u0, S.v0); consider(S.u1, S.v0); consider(S.u0, S.v1); consider(S.u1, S.v1);
        if (opt.variant == "bounds") {
          for (int e = 0; e < 4; ++e) {
            int cpt = 0, ccrv = 0, cst = 0;
            double* cpar = nullptr;
            SISLIntcurve** cw = nullptr;
            s1953(sp.bound[e], P, 3, aepsco, aepsge, &cpt, &cpar, &ccrv, &cw, &cst);
            auto on_edge = [&](double w) {
              if (e == 0) consider(S.u0, w); else if (e == 1) consider(S.u1, w);
              else if (e == 2) consider(w, S.v0); else consider(w, S.v1);
            };
            if (cst >= 0) {
              for (int k = 0; k < cpt; ++k) on_edge(cpar[k]);
              for (int k = 0; k < ccrv; ++k)
                if (cw[k] && cw[k]->ipoint > 0) {
                  on_edge(cw[k]->epar1[0]);
                  on_edge(cw[k]->epar1[cw[k]->ipoint - 1]);
                }
              r.candidates += cpt + ccrv;
            }
            if (cpar) free(cpar);
            if (cw) freeIntcrvlist(cw, ccrv);
          }
        }
        r.ok = std::isfinite(best);
        r.distance = std::sqrt(best);
        if (!r.ok) r.error = "no candidate";
      }
      if (gpar) free(gpar);
      if (wcurve) freeIntcrvlist(wcurve, jcrv);
      return;
    }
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
    if (ss.count(q["a"].get<std::string>())) {
      o = surface_distance_fields(ss.at(q["a"].get<std::string>()).S, targets[i], r.distance, r.u, r.v,
                                  d.tolerance);
      o["stats"]["candidates"] = r.candidates;
      return o;
    }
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
  std::string fn = has_intersect ? "-s1371" : !ss.empty() ? (opt.variant == "bounds" ? "-s1954+bounds" : "-s1954") : "-s1953";
  json out = run_all(d, opt.repeat, std::string("sisl-") + SISL_PKG_VERSION + fn,
                     compute, emit);
  out["aepsge"] = aepsge;
  std::cout << out.dump() << "\n";
  for (auto& [k, s] : sc) freeCurve(s);
  for (auto& [k, sp] : ss) {
    for (auto* b : sp.bound) if (b) freeCurve(b);
    freeSurf(sp.surf);
  }
  return 0;
}
