//! Fuzz target: the clipping solver on arbitrary Bernstein coefficients.
//!
//! Bytes become up to 24 finite coefficients (each from 8 bytes, scaled into
//! a range that keeps squares finite), a parameter tolerance and a value
//! tolerance. Asserted: no panic, no hang (the caps turn pathological input
//! into a typed error), every zero in [0, 1], sorted, finite; every zero
//! interval inside [0, 1].
#![no_main]

use bezclip::bernstein::Bernstein;
use bezclip::clip::{find_roots, RootOptions, SolveStats};
use libfuzzer_sys::fuzz_target;

fn number(chunk: &[u8]) -> f64 {
    let mut b = [0u8; 8];
    b[..chunk.len()].copy_from_slice(chunk);
    let x = f64::from_le_bytes(b);
    if x.is_finite() {
        x.clamp(-1e100, 1e100)
    } else {
        0.0
    }
}

fuzz_target!(|data: &[u8]| {
    if data.len() < 10 {
        return;
    }
    let param_tol = 10f64.powi(-((data[0] % 15) as i32) - 1);
    let value_tol = if data[1] % 2 == 0 { 0.0 } else { 10f64.powi(-((data[1] % 30) as i32)) };
    let coeffs: Vec<f64> = data[2..].chunks(8).take(24).map(number).collect();
    let p = Bernstein::new(&coeffs);
    let mut stats = SolveStats::default();
    if let Ok(r) = find_roots(&p, &RootOptions::new(param_tol, value_tol), &mut stats) {
        let mut last = f64::NEG_INFINITY;
        for z in &r.roots {
            assert!(z.t.is_finite() && (0.0..=1.0).contains(&z.t), "zero outside [0, 1]: {}", z.t);
            assert!(z.t >= last, "zeros not sorted");
            last = z.t;
        }
        for iv in &r.zero_intervals {
            assert!(0.0 <= iv[0] && iv[0] <= iv[1] && iv[1] <= 1.0, "bad interval {iv:?}");
        }
    }
});
