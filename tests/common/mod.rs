//! Helpers shared by the native test files. Random draws come from the simulator's own
//! seeded RNG (`ekf_slam::sim::Rng`: ChaCha8, 53-bit uniforms), so the tests and the
//! simulator share one portable source.

#![allow(dead_code)]

use core::f64::consts::PI;

pub use ekf_slam::sim::Rng;

/// Uniform on [lo, hi).
pub fn uniform(rng: &mut Rng, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * rng.uniform()
}

/// A standard normal from two fresh uniforms (Box–Muller, cosine branch only): unlike
/// `Rng::normal` it keeps no spare, so each call consumes exactly two draws and a test's
/// sequence does not depend on how many normals came before.
pub fn gauss(rng: &mut Rng) -> f64 {
    let u1 = rng.uniform().max(1e-300);
    (-2.0 * u1.ln()).sqrt() * (2.0 * PI * rng.uniform()).cos()
}
