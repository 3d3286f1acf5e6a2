// OpenCASCADE peer for the bezclip benchmark workloads.
//
//   occt_bench FILE [--variant proj|proj+ends|brep] [--repeat N] [--tol T]
//
// distance (curve a, point b):
//   proj       GeomAPI_ProjectPointOnCurve, LowerDistance() (orthogonal
//              projections only: an end-point minimum is not seen; no
//              projection at all is reported as an error).
//   proj+ends  the same, then min with the distances to the two end points.
//   brep       BRepExtrema_DistShapeShape(edge, vertex) (end points included).
// distance (surface a, point or ball b), W3 W4 W5: the surface becomes a
//   Geom_BSplineSurface (poles, weights, knots + multiplicities); for a ball
//   the peers measure the distance to its center and subtract the radius
//   (distance = max(0, d - r), signed_distance = d - r).
//   proj       GeomAPI_ProjectPointOnSurf(P, surface) (default algorithm,
//              Extrema_ExtAlgo_Grad), LowerDistance() over its solutions
//              (orthogonal projections only; none at all is an error).
//   proj+ends  the same, then min with GeomAPI_ProjectPointOnCurve on the four
//              boundary curves (UIso/VIso at the parameter bounds, built once)
//              and the distances to the four corners.
//   brep       BRepExtrema_DistShapeShape(face, vertex), the face from
//              BRepBuilderAPI_MakeFace(surface) (edges and vertices included).
// intersect (2D curve a, disk b):
//   Geom2dAPI_InterCurveCurve(curve, Geom2d_Circle, tol), tol = --tol or the
//   document tolerance; every IntRes2d point with its ParamOnFirst(), and one
//   point (the middle) per tangential segment.
//
// The curves (and, for brep, their edges) are built once, outside the timing;
// the timed part of a query is what a caller does per question (build the
// algorithm object, run it, read the answer).

#include "bench_common.hpp"

#include <Standard_Failure.hxx>
#include <Standard_Version.hxx>
#include <gp_Pnt.hxx>
#include <gp_Pnt2d.hxx>
#include <gp_Ax2d.hxx>
#include <gp_Dir2d.hxx>
#include <TColgp_Array1OfPnt.hxx>
#include <TColgp_Array1OfPnt2d.hxx>
#include <TColStd_Array1OfReal.hxx>
#include <TColStd_Array1OfInteger.hxx>
#include <Geom_Curve.hxx>
#include <Geom_Surface.hxx>
#include <Geom_BSplineSurface.hxx>
#include <GeomAPI_ProjectPointOnSurf.hxx>
#include <BRepBuilderAPI_MakeFace.hxx>
#include <TopoDS_Face.hxx>
#include <TColgp_Array2OfPnt.hxx>
#include <TColStd_Array2OfReal.hxx>
#include <Precision.hxx>
#include <Geom_BezierCurve.hxx>
#include <Geom_BSplineCurve.hxx>
#include <Geom2d_Curve.hxx>
#include <Geom2d_BezierCurve.hxx>
#include <Geom2d_BSplineCurve.hxx>
#include <Geom2d_Circle.hxx>
#include <GeomAPI_ProjectPointOnCurve.hxx>
#include <Geom2dAPI_InterCurveCurve.hxx>
#include <Geom2dInt_GInter.hxx>
#include <IntRes2d_IntersectionPoint.hxx>
#include <IntRes2d_IntersectionSegment.hxx>
#include <BRepBuilderAPI_MakeEdge.hxx>
#include <BRepBuilderAPI_MakeVertex.hxx>
#include <BRepExtrema_DistShapeShape.hxx>
#include <TopoDS_Edge.hxx>
#include <TopoDS_Vertex.hxx>

using namespace peerbench;

static const char* USAGE =
    "usage: occt_bench FILE [--variant proj|proj+ends|brep] [--repeat N] [--tol T]\n";

struct Answer {
  bool ok = false;
  std::string error;
  double distance = 0, param = 0;
  double u = 0, v = 0;  // surface distance: foot parameters
  bool have_uv = true;
  gp_Pnt foot;          // surface distance (brep): the point OCCT reports
  std::vector<std::pair<double, bool>> params;  // intersect: (t, tangent)
  int candidates = 0;
};

// Compress a full knot vector into OCCT knots + multiplicities.
static void knots_mults(const CurveData& c, TColStd_Array1OfReal*& K, TColStd_Array1OfInteger*& M) {
  std::vector<double> k;
  std::vector<int> m;
  for (double x : c.knots) {
    if (!k.empty() && x == k.back()) m.back()++;
    else { k.push_back(x); m.push_back(1); }
  }
  K = new TColStd_Array1OfReal(1, (int)k.size());
  M = new TColStd_Array1OfInteger(1, (int)k.size());
  for (size_t i = 0; i < k.size(); ++i) { K->SetValue((int)i + 1, k[i]); M->SetValue((int)i + 1, m[i]); }
}

static Handle(Geom_Curve) make3d(const CurveData& c) {
  int n = (int)c.points.size();
  TColgp_Array1OfPnt P(1, n);
  TColStd_Array1OfReal W(1, n);
  for (int i = 0; i < n; ++i) {
    P.SetValue(i + 1, gp_Pnt(c.points[i][0], c.points[i][1], c.dim > 2 ? c.points[i][2] : 0.0));
    W.SetValue(i + 1, c.weights[i]);
  }
  if (c.bezier) return new Geom_BezierCurve(P, W);
  TColStd_Array1OfReal* K; TColStd_Array1OfInteger* M;
  knots_mults(c, K, M);
  Handle(Geom_Curve) h = new Geom_BSplineCurve(P, W, *K, *M, c.degree);
  delete K; delete M;
  return h;
}

static Handle(Geom2d_Curve) make2d(const CurveData& c) {
  int n = (int)c.points.size();
  TColgp_Array1OfPnt2d P(1, n);
  TColStd_Array1OfReal W(1, n);
  for (int i = 0; i < n; ++i) {
    P.SetValue(i + 1, gp_Pnt2d(c.points[i][0], c.points[i][1]));
    W.SetValue(i + 1, c.weights[i]);
  }
  if (c.bezier) return new Geom2d_BezierCurve(P, W);
  TColStd_Array1OfReal* K; TColStd_Array1OfInteger* M;
  knots_mults(c, K, M);
  Handle(Geom2d_Curve) h = new Geom2d_BSplineCurve(P, W, *K, *M, c.degree);
  delete K; delete M;
  return h;
}

static void knots_mults(const std::vector<double>& full, TColStd_Array1OfReal*& K,
                        TColStd_Array1OfInteger*& M) {
  CurveData c;
  c.knots = full;
  knots_mults(c, K, M);
}

static Handle(Geom_BSplineSurface) make_surf(const SurfData& S) {
  int nu = S.nu(), nv = S.nv();
  TColgp_Array2OfPnt P(1, nu, 1, nv);
  TColStd_Array2OfReal W(1, nu, 1, nv);
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      P.SetValue(i + 1, j + 1, gp_Pnt(S.points[i][j][0], S.points[i][j][1], S.points[i][j][2]));
      W.SetValue(i + 1, j + 1, S.weights[i][j]);
    }
  TColStd_Array1OfReal *KU, *KV; TColStd_Array1OfInteger *MU, *MV;
  knots_mults(S.knots_u, KU, MU);
  knots_mults(S.knots_v, KV, MV);
  Handle(Geom_BSplineSurface) h = new Geom_BSplineSurface(P, W, *KU, *KV, *MU, *MV, S.deg_u, S.deg_v);
  delete KU; delete KV; delete MU; delete MV;
  return h;
}

struct SurfPeer {
  SurfData S;
  Handle(Geom_BSplineSurface) surf;
  Handle(Geom_Curve) bound[4];  // u = u0, u = u1 (curves in v); v = v0, v = v1 (curves in u)
  gp_Pnt corner[4];
  TopoDS_Face face;
};

int main(int argc, char** argv) {
  Options opt = parse_args(argc, argv, USAGE);
  if (opt.variant.empty()) opt.variant = "proj";
  if (opt.variant != "proj" && opt.variant != "proj+ends" && opt.variant != "brep") {
    std::cerr << USAGE;
    return 2;
  }
  Doc d = load_doc(opt.path);
  double tol = opt.tol > 0 ? opt.tol : d.tolerance;

  // Prebuild every curve used by a query.
  std::map<std::string, CurveData> cdata;
  std::map<std::string, Handle(Geom_Curve)> c3;
  std::map<std::string, Handle(Geom2d_Curve)> c2;
  std::map<std::string, TopoDS_Edge> edges;
  std::map<std::string, SurfPeer> sdata;
  for (auto& q : d.queries) {
    std::string a = q["a"];
    if (cdata.count(a) || !d.shapes.count(a)) continue;
    if (sdata.count(a)) continue;
    SurfData S;
    if (surface_data(d.shapes[a], S)) {
      SurfPeer& sp = sdata[a];
      sp.S = S;
      sp.surf = make_surf(S);
      sp.bound[0] = sp.surf->UIso(S.u0); sp.bound[1] = sp.surf->UIso(S.u1);
      sp.bound[2] = sp.surf->VIso(S.v0); sp.bound[3] = sp.surf->VIso(S.v1);
      sp.corner[0] = sp.surf->Value(S.u0, S.v0); sp.corner[1] = sp.surf->Value(S.u1, S.v0);
      sp.corner[2] = sp.surf->Value(S.u0, S.v1); sp.corner[3] = sp.surf->Value(S.u1, S.v1);
      if (opt.variant == "brep") sp.face = BRepBuilderAPI_MakeFace(sp.surf, Precision::Confusion()).Face();
      continue;
    }
    CurveData c;
    if (!curve_data(d.shapes[a], c)) continue;
    cdata[a] = c;
    if (c.dim == 3) {
      c3[a] = make3d(c);
      if (opt.variant == "brep") edges[a] = BRepBuilderAPI_MakeEdge(c3[a]).Edge();
    } else {
      c2[a] = make2d(c);
    }
  }

  size_t nq = d.queries.size();
  std::vector<Answer> ans(nq);
  // Surface queries: the point / ball of each query, read once (untimed).
  std::vector<Target> targets(nq);
  for (size_t i = 0; i < nq; ++i) {
    std::string b = d.queries[i]["b"];
    if (d.shapes.count(b)) targets[i] = target_of(d.shapes[b]);
  }
  bool any_distance = false;

  auto compute = [&](size_t i) {
    const json& q = d.queries[i];
    Answer& r = ans[i];
    r = Answer();
    std::string op = q["op"], a = q["a"], b = q["b"];
    if (sdata.count(a) && d.shapes.count(b) && op == "distance") {
      const SurfPeer& sp = sdata.at(a);
      const Target& t = targets[i];
      if (!t.ok) { r.error = "unsupported shapes"; return; }
      gp_Pnt P(t.p[0], t.p[1], t.p[2]);
      try {
        if (opt.variant == "brep") {
          TopoDS_Vertex V = BRepBuilderAPI_MakeVertex(P).Vertex();
          BRepExtrema_DistShapeShape ext(sp.face, V);
          if (!ext.IsDone() || ext.NbSolution() < 1) { r.error = "not done"; return; }
          r.ok = true;
          r.distance = ext.Value();
          r.candidates = ext.NbSolution();
          r.foot = ext.PointOnShape1(1);
          r.have_uv = ext.SupportTypeShape1(1) == BRepExtrema_IsInFace;
          if (r.have_uv) ext.ParOnFaceS1(1, r.u, r.v);
          return;
        }
        GeomAPI_ProjectPointOnSurf proj(P, sp.surf);
        r.candidates = proj.NbPoints();
        if (proj.NbPoints() > 0) {
          r.ok = true;
          r.distance = proj.LowerDistance();
          proj.LowerDistanceParameters(r.u, r.v);
        }
        if (opt.variant == "proj+ends") {
          const SurfData& S = sp.S;
          for (int k = 0; k < 4; ++k) {
            GeomAPI_ProjectPointOnCurve pc(P, sp.bound[k]);
            if (pc.NbPoints() > 0 && (!r.ok || pc.LowerDistance() < r.distance)) {
              r.ok = true;
              r.distance = pc.LowerDistance();
              double w = pc.LowerDistanceParameter();
              if (k < 2) { r.u = k == 0 ? S.u0 : S.u1; r.v = w; }
              else { r.v = k == 2 ? S.v0 : S.v1; r.u = w; }
            }
          }
          const double cu[4] = {S.u0, S.u1, S.u0, S.u1}, cv[4] = {S.v0, S.v0, S.v1, S.v1};
          for (int k = 0; k < 4; ++k) {
            double e = P.Distance(sp.corner[k]);
            if (!r.ok || e < r.distance) { r.ok = true; r.distance = e; r.u = cu[k]; r.v = cv[k]; }
          }
        }
        if (!r.ok) r.error = "no projection";
      } catch (const Standard_Failure& e) {
        r.ok = false;
        r.error = std::string("Standard_Failure: ") + (e.GetMessageString() ? e.GetMessageString() : "");
      }
      return;
    }
    if (!cdata.count(a) || !d.shapes.count(b)) { r.error = "unsupported shapes"; return; }
    const CurveData& c = cdata[a];
    const Shape& sb = d.shapes.at(b);
    try {
      if (op == "distance" && sb.type == "point" && c.dim == 3) {
        const json& at = sb.raw["at"];
        gp_Pnt P(at[0].get<double>(), at[1].get<double>(), at[2].get<double>());
        if (opt.variant == "brep") {
          TopoDS_Vertex V = BRepBuilderAPI_MakeVertex(P).Vertex();
          BRepExtrema_DistShapeShape ext(edges[a], V);
          if (!ext.IsDone() || ext.NbSolution() < 1) { r.error = "not done"; return; }
          r.ok = true;
          r.distance = ext.Value();
          r.candidates = ext.NbSolution();
          if (ext.SupportTypeShape1(1) == BRepExtrema_IsOnEdge) ext.ParOnEdgeS1(1, r.param);
          else {
            // a vertex of the edge: the end point nearest the solution
            gp_Pnt s = ext.PointOnShape1(1);
            gp_Pnt p0 = c3[a]->Value(c.t0), p1 = c3[a]->Value(c.t1);
            r.param = s.Distance(p0) <= s.Distance(p1) ? c.t0 : c.t1;
          }
          return;
        }
        GeomAPI_ProjectPointOnCurve proj(P, c3[a]);
        r.candidates = proj.NbPoints();
        if (proj.NbPoints() > 0) {
          r.ok = true;
          r.distance = proj.LowerDistance();
          r.param = proj.LowerDistanceParameter();
        }
        if (opt.variant == "proj+ends") {
          double e0 = P.Distance(c3[a]->Value(c.t0)), e1 = P.Distance(c3[a]->Value(c.t1));
          if (!r.ok || e0 < r.distance) { r.ok = true; r.distance = e0; r.param = c.t0; }
          if (e1 < r.distance) { r.distance = e1; r.param = c.t1; }
        }
        if (!r.ok) r.error = "no projection";
        return;
      }
      if (op == "intersect" && sb.type == "sphere" && c.dim == 2) {
        auto ctr = vec(sb.raw["center"]);
        double rad = sb.raw["radius"].get<double>();
        Handle(Geom2d_Circle) circ =
            new Geom2d_Circle(gp_Ax2d(gp_Pnt2d(ctr[0], ctr[1]), gp_Dir2d(1, 0)), rad);
        Geom2dAPI_InterCurveCurve inter(c2[a], circ, tol);
        const Geom2dInt_GInter& g = inter.Intersector();
        if (!g.IsDone()) { r.error = "not done"; return; }
        for (int k = 1; k <= g.NbPoints(); ++k) r.params.push_back({g.Point(k).ParamOnFirst(), false});
        for (int k = 1; k <= g.NbSegments(); ++k) {
          const IntRes2d_IntersectionSegment& s = g.Segment(k);
          double u0 = s.HasFirstPoint() ? s.FirstPoint().ParamOnFirst() : c.t0;
          double u1 = s.HasLastPoint() ? s.LastPoint().ParamOnFirst() : c.t1;
          r.params.push_back({0.5 * (u0 + u1), true});
        }
        std::sort(r.params.begin(), r.params.end());
        r.candidates = g.NbPoints() + g.NbSegments();
        r.ok = true;
        return;
      }
      r.error = "unsupported query";
    } catch (const Standard_Failure& e) {
      r.ok = false;
      r.error = std::string("Standard_Failure: ") + (e.GetMessageString() ? e.GetMessageString() : "");
    }
  };

  auto emit = [&](size_t i) -> json {
    const Answer& r = ans[i];
    const json& q = d.queries[i];
    json o;
    if (!r.ok) { o["error"] = r.error; return o; }
    if (sdata.count(q["a"].get<std::string>())) {
      any_distance = true;
      const SurfPeer& sp = sdata.at(q["a"].get<std::string>());
      double u = r.u, v = r.v;
      if (!r.have_uv) {
        // BRepExtrema's foot on an edge or vertex: its (u, v) by projecting
        // that point back (untimed; only for the reported place).
        GeomAPI_ProjectPointOnSurf back(r.foot, sp.surf);
        if (back.NbPoints() > 0) back.LowerDistanceParameters(u, v);
        else { u = sp.S.u0; v = sp.S.v0; }
      }
      o = surface_distance_fields(sp.S, targets[i], r.distance, u, v, d.tolerance);
      o["stats"]["candidates"] = r.candidates;
      return o;
    }
    const CurveData& c = cdata[q["a"].get<std::string>()];
    if (q["op"] == "distance") {
      any_distance = true;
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

  std::string peer = std::string("occt-") + OCC_VERSION_COMPLETE;
  json out = run_all(d, opt.repeat, peer, compute, emit);
  bool has_intersect = false;
  for (auto& q : d.queries) has_intersect |= q["op"] == "intersect";
  out["peer"] = peer + (has_intersect && !any_distance ? "-InterCurveCurve" : "-" + opt.variant);
  if (has_intersect) out["tol"] = tol;
  std::cout << out.dump() << "\n";
  return 0;
}
