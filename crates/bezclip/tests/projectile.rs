//! Projectiles and bouncing balls, against closed forms written here:
//! the parabola x₀ + v·t + g·t²/2, the drop-and-bounce sequence of a ball
//! on a floor (times √(2(h - r)/g) then 2·eᵏ·v₁/g), reflections about an
//! inclined plane patch (normal part scaled by -e, tangential part kept),
//! energy |v|²/2 - g·x conserved in flight, and contact points on the
//! obstacle at distance r from the center.

use bezclip::curve::Curve;
use bezclip::document::bounce::{parse_bounce, simulate_scene};
use bezclip::motion::{launch_velocity, parabola, simulate_bounces, BounceOptions, BounceStop, Bounces};
use bezclip::query::{QueryOptions, QueryStats};
use bezclip::shape::{Plane, Shape};
use bezclip::surface::{RationalBezierSurface, Surface};

mod support;
use support::{dot, sub};

type V = [f64; 3];

const TOL: f64 = 1e-9;

fn dist(a: &V, b: &V) -> f64 {
    dot(&sub(a, b), &sub(a, b)).sqrt()
}

fn exact(x0: &V, v: &V, g: &V, t: f64) -> V {
    std::array::from_fn(|c| x0[c] + v[c] * t + 0.5 * g[c] * t * t)
}

#[test]
fn the_parabola_is_the_exact_flight() {
    let (x0, v, g) = ([0.5, -1.0, 2.0], [3.0, 1.0, 4.0], [0.0, 0.0, -9.81]);
    for (t0, duration) in [(0.0, 1.0), (2.5, 0.3)] {
        let c: Curve = parabola(&x0, &v, &g, t0, duration, 3);
        assert_eq!(c.domain(), (t0, t0 + duration));
        for i in 0..=50 {
            let t = t0 + duration * i as f64 / 50.0;
            let want = exact(&x0, &v, &g, t - t0);
            assert!(dist(&c.eval(t), &want) <= 1e-14, "t = {t}");
        }
        let cp = c.pieces[0].bezier.control_points();
        assert!(dist(&cp[1], &exact(&x0, &v, &[0.0; 3], 0.5 * duration)) <= 1e-15);
    }
    // 45° at speed √2 in 3D, azimuth 90°: (0, 1, 1).
    let v = launch_velocity(2f64.sqrt(), 45.0, 90.0, 3);
    assert!(dist(&v, &[0.0, 1.0, 1.0]) <= 1e-15);
}

fn run(obstacles: &[Shape], x0: &V, v: &V, opts: &BounceOptions) -> Bounces {
    let mut stats = QueryStats::default();
    simulate_bounces(obstacles, x0, v, 3, opts, &QueryOptions::with_tolerance(TOL), &mut stats).expect("simulation")
}

/// Energy per unit mass |v|²/2 - g·x at the start and the end of each
/// flight.
fn check_flights(b: &Bounces, g: &V) {
    for (k, f) in b.flights.iter().enumerate() {
        let e0 = 0.5 * dot(&f.velocity, &f.velocity) - dot(g, &f.start);
        let v1 = f.velocity_at(f.t1, g);
        let x1 = exact(&f.start, &f.velocity, g, f.t1 - f.t0);
        let e1 = 0.5 * dot(&v1, &v1) - dot(g, &x1);
        assert!((e0 - e1).abs() <= 1e-9 * (1.0 + e0.abs()), "flight {k}: energy {e0} -> {e1}");
        if k > 0 {
            // Each flight starts where the previous one ended.
            let prev = &b.flights[k - 1];
            assert!(dist(&prev.position(prev.t1, g), &f.start) <= 1e-12 && (prev.t1 - f.t0).abs() <= 1e-15);
        }
    }
}

#[test]
fn ball_dropped_on_a_floor_bounces_with_restitution() {
    let (h, r, g, e) = (2.0, 0.1, 9.81, 0.6);
    let gv = [0.0, 0.0, -g];
    let floor = Shape::Plane(Plane { origin: [0.0, 0.0, 0.0], normal: [0.0, 0.0, 1.0] });
    let opts = BounceOptions { radius: r, gravity: gv, restitution: e, max_bounces: 5, duration: 10.0, rest_speed: 1e-6 };
    let b = run(&[floor], &[0.2, 0.3, h], &[0.0; 3], &opts);
    assert_eq!(b.stop, BounceStop::MaxBounces);
    assert_eq!(b.contacts.len(), 5);
    let t1 = (2.0 * (h - r) / g).sqrt();
    let v1 = g * t1;
    let mut t = t1;
    let mut vk = v1;
    for (k, c) in b.contacts.iter().enumerate() {
        let dt_tol = 4.0 * TOL / vk * (k + 1) as f64;
        assert!((c.place.time - t).abs() <= dt_tol, "contact {k}: time {} vs {t}", c.place.time);
        assert!((c.place.center[2] - r).abs() <= 2.0 * TOL);
        assert!(dist(&c.normal, &[0.0, 0.0, 1.0]) <= 1e-12);
        // Restitution: the normal speed out is e times the one in.
        let (vin, vout) = (dot(&c.velocity_in, &c.normal), dot(&c.velocity_out, &c.normal));
        assert!((vin + vk).abs() <= 1e-7 * vk, "contact {k}: speed in {vin} vs {}", -vk);
        assert!((vout + e * vin).abs() <= 1e-12 * vk);
        vk *= e;
        t += 2.0 * vk / g;
    }
    check_flights(&b, &gv);
}

#[test]
fn reflection_on_an_inclined_plane_patch() {
    // The plane z = 0.2 x as a bicubic patch over [-3, 3]²; the contact
    // normal is (-0.2, 0, 1)/|..|; the tangential velocity is kept.
    let slope = 0.2;
    let pts: Vec<Vec<V>> = (0..4)
        .map(|i| {
            (0..4)
                .map(|j| {
                    let (x, y) = (-3.0 + 2.0 * i as f64, -3.0 + 2.0 * j as f64);
                    [x, y, slope * x]
                })
                .collect()
        })
        .collect();
    let patch = Shape::Surface(Surface::from_bezier(RationalBezierSurface::new(&pts, None)));
    let n_len = (1.0 + slope * slope).sqrt();
    let n = [-slope / n_len, 0.0, 1.0 / n_len];
    let gv = [0.0, 0.0, -9.81];
    let (r, e) = (0.15, 0.8);
    let opts = BounceOptions { radius: r, gravity: gv, restitution: e, max_bounces: 4, duration: 3.0, rest_speed: 1e-6 };
    let b = run(&[patch], &[-1.0, 0.5, 2.0], &[0.7, -0.2, 0.5], &opts);
    assert!(!b.contacts.is_empty());
    for (k, c) in b.contacts.iter().enumerate() {
        // On the plane, at distance r from the center, along the normal.
        let at = c.place.at.point;
        assert!((at[2] - slope * at[0]).abs() <= 1e-9, "contact {k} off the plane: {at:?}");
        assert!((dist(&c.place.center, &at) - r).abs() <= 2.0 * TOL);
        assert!(dist(&c.normal, &n) <= 1e-6, "normal {:?}", c.normal);
        let vin_n = dot(&c.velocity_in, &n);
        let vout_n = dot(&c.velocity_out, &n);
        assert!((vout_n + e * vin_n).abs() <= 1e-6 * vin_n.abs());
        let tin = sub(&c.velocity_in, &[n[0] * vin_n, n[1] * vin_n, n[2] * vin_n]);
        let tout = sub(&c.velocity_out, &[n[0] * vout_n, n[1] * vout_n, n[2] * vout_n]);
        assert!(dist(&tin, &tout) <= 1e-6 * (1.0 + dot(&tin, &tin).sqrt()));
        // Energy drops by (1 - e²)(v·n)²/2 at the contact.
        let drop = 0.5 * (dot(&c.velocity_in, &c.velocity_in) - dot(&c.velocity_out, &c.velocity_out));
        assert!((drop - 0.5 * (1.0 - e * e) * vin_n * vin_n).abs() <= 1e-6 * (1.0 + drop));
        // Closed form of the first contact: the center reaches the plane
        // offset by r along the normal, n·(x(t) - o) = r.
        if k == 0 {
            let f = |t: f64| dot(&n, &exact(&[-1.0, 0.5, 2.0], &[0.7, -0.2, 0.5], &gv, t)) - r;
            // f is a quadratic: solve by the formula.
            let (a2, a1, a0) = (0.5 * dot(&n, &gv), dot(&n, &[0.7, -0.2, 0.5]), f(0.0));
            let t = (-a1 - (a1 * a1 - 4.0 * a2 * a0).sqrt()) / (2.0 * a2);
            assert!((c.place.time - t).abs() <= 1e-8, "first contact {} vs {t}", c.place.time);
        }
    }
    check_flights(&b, &gv);
}

#[test]
fn scenes_are_checked_and_run() {
    let scene = r#"{ "version": 1, "shapes": { "floor": { "type": "plane", "origin": [0, 0, 0], "normal": [0, 0, 1] } },
        "bounce": { "radius": 0.1, "from": [0, 0, 1], "speed": 2, "elevation": 60, "restitution": 0.5,
                    "bounces": 3, "obstacles": ["floor"] } }"#;
    let s = parse_bounce(scene).expect("a valid scene");
    let b = simulate_scene(&s).expect("runs");
    assert_eq!(b.contacts.len(), 3);
    let bad = r#"{ "version": 1, "shapes": { "floor": { "type": "plane", "origin": [0, 0, 0], "normal": [0, 0, 1] },
                                           "p": { "type": "point", "at": [0, 0] } },
        "bounce": { "radius": -1, "from": [0, 0, 1], "velocity": [1, 0], "restitution": 2, "obstacles": ["floor", "nope", "p"] } }"#;
    let lines = parse_bounce(bad).unwrap_err().lines();
    assert_eq!(
        lines,
        [
            "bounce.radius: radius must be finite and > 0 (got -1)",
            "bounce.velocity: has 2 coordinates, but bounce.from has 3",
            "bounce.restitution: must lie in [0, 1] (got 2)",
        ],
        "{lines:?}"
    );
    let bad = r#"{ "version": 1, "shapes": { "p": { "type": "point", "at": [0, 0] }, "q": { "type": "ray", "origin": [0, 0, 0], "direction": [1, 0, 0] } },
        "bounce": { "radius": 1, "from": [0, 0, 1], "velocity": [1, 0, 0], "obstacles": ["nope", "p", "q"] } }"#;
    assert_eq!(
        parse_bounce(bad).unwrap_err().lines(),
        [
            "bounce.obstacles[0]: no shape named \"nope\"",
            "bounce.obstacles[1]: shape \"p\" is 2D but the launch point is 3D",
            "bounce.obstacles[2]: a ball cannot bounce on a ray (first_contact does not take it)",
        ]
    );
    assert_eq!(
        parse_bounce(r#"{ "version": 1, "shapes": {} }"#).unwrap_err().lines()[0],
        "bounce: missing (expected the launch: {\"radius\", \"from\", \"velocity\" or \"speed\", \"obstacles\", ...})"
    );
}
