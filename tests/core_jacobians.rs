//! Every Jacobian of the chapter's models against a central difference, relative error
//! < 1e-6, at seeded random states — and the filter's use of them.

mod common;

use common::uniform;
use common::Rng;

use core::f64::consts::PI;

use ekf_slam::filter::models::{
    expected_measurement, inverse_measurement, motion, motion_jacobian, process_noise, NoiseConfig,
};
use ekf_slam::math::wrap_angle;
use ekf_slam::{Config, EkfSlam, Feature};
use nalgebra::{DMatrix, Matrix2, Matrix3, Vector2, Vector3};

const TOL: f64 = 1e-6;
/// Central-difference step: truncation error O(h²) ≈ 1e-12, rounding ≈ 1e-16/h ≈ 1e-10.
const H: f64 = 1e-6;

/// ‖a − b‖_max / ‖b‖_max: the error relative to the size of the numerical Jacobian.
fn rel_err(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    let scale = b.abs().max();
    assert!(scale > 0.0, "a Jacobian that is zero cannot check anything");
    (a - b).abs().max() / scale
}

/// Central difference of `f` at `x`; output rows listed in `angle_rows` are differenced
/// through `wrap_angle`, so a value crossing ±π does not look like a 2π jump.
fn central_difference(f: impl Fn(&[f64]) -> Vec<f64>, x: &[f64], angle_rows: &[usize]) -> DMatrix<f64> {
    let m = f(x).len();
    let mut j = DMatrix::zeros(m, x.len());
    for c in 0..x.len() {
        let mut plus = x.to_vec();
        let mut minus = x.to_vec();
        plus[c] += H;
        minus[c] -= H;
        let (fp, fm) = (f(&plus), f(&minus));
        for r in 0..m {
            let d = if angle_rows.contains(&r) { wrap_angle(fp[r] - fm[r]) } else { fp[r] - fm[r] };
            j[(r, c)] = d / (2.0 * H);
        }
    }
    j
}

fn dm3(m: &Matrix3<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(3, 3, |r, c| m[(r, c)])
}

/// G_x against the difference of `motion` over the pose; the θ column is the only
/// non-trivial one, so it is checked on its own as well (the identity would otherwise
/// dominate the scale).
fn check_motion_jacobian(pose: Vector3<f64>, v: f64, omega: f64, dt: f64) {
    let analytic = dm3(&motion_jacobian(pose[2], v, omega, dt));
    let numeric = central_difference(
        |p| motion(&Vector3::new(p[0], p[1], p[2]), v, omega, dt).as_slice().to_vec(),
        pose.as_slice(),
        &[2],
    );
    let e = rel_err(&analytic, &numeric);
    assert!(e < TOL, "G_x at {pose:?}, v {v}, ω {omega}, dt {dt}: rel err {e:e}\n{analytic}{numeric}");
    let col = |m: &DMatrix<f64>| DMatrix::from_fn(2, 1, |r, _| m[(r, 2)]);
    let e = rel_err(&col(&analytic), &col(&numeric));
    assert!(e < TOL, "∂(x', y')/∂θ at θ = {}, ω dt = {}: rel err {e:e}", pose[2], omega * dt);
}

#[test]
fn motion_jacobian_matches_central_differences_at_random_states() {
    let mut rng = Rng::new(1);
    for _ in 0..500 {
        let pose =
            Vector3::new(uniform(&mut rng, -10.0, 10.0), uniform(&mut rng, -10.0, 10.0), uniform(&mut rng, -PI, PI));
        let v = uniform(&mut rng, -2.0, 2.0);
        let omega = uniform(&mut rng, -3.0, 3.0);
        let dt = uniform(&mut rng, 0.01, 1.0);
        check_motion_jacobian(pose, v, omega, dt);
    }
}

#[test]
fn motion_jacobian_has_the_chapter_signs_not_thruns() {
    // θ = 0, v = 1, ω = π/2, dt = 1: a quarter circle of radius 2/π ending at (2/π, 2/π).
    // ∂x'/∂θ = (v/ω)(cos(θ+ωΔt) − cos θ) = −2/π, ∂y'/∂θ = (v/ω)(sin(θ+ωΔt) − sin θ) = 2/π.
    let g = motion_jacobian(0.0, 1.0, PI / 2.0, 1.0);
    let r = 2.0 / PI;
    assert!((g[(0, 2)] + r).abs() < 1e-12 && (g[(1, 2)] - r).abs() < 1e-12, "{g}");
    let end = motion(&Vector3::zeros(), 1.0, PI / 2.0, 1.0);
    assert!((end - Vector3::new(r, r, PI / 2.0)).abs().max() < 1e-12, "{end}");
}

#[test]
fn motion_jacobian_either_side_of_the_sinc_branch_point() {
    // math::sinc switches to its Taylor series at |u| = 1e-4 on the half angle u = ωΔt/2,
    // i.e. at |ωΔt| = 2e-4.
    let mut rng = Rng::new(2);
    for _ in 0..200 {
        let pose = Vector3::new(uniform(&mut rng, -5.0, 5.0), uniform(&mut rng, -5.0, 5.0), uniform(&mut rng, -PI, PI));
        let v = uniform(&mut rng, 0.1, 2.0);
        let dt = uniform(&mut rng, 0.05, 1.0);
        for turn in [2e-4 * (1.0 + 1e-9), 2e-4 * (1.0 - 1e-9), 2e-4 * 1.01, 2e-4 * 0.99, 1e-9, 0.0] {
            for sign in [1.0, -1.0] {
                check_motion_jacobian(pose, v, sign * turn / dt, dt);
            }
        }
    }
}

#[test]
fn motion_jacobian_at_headings_near_plus_minus_pi() {
    for theta in [PI, PI - 1e-9, PI - 1e-7, -PI + 1e-9, -PI + 1e-7, -PI + 1e-3, PI - 1e-3] {
        for (v, omega) in [(1.0, 0.5), (0.7, -0.5), (1.0, 0.0), (1.3, 1e-5), (0.4, -2.0)] {
            check_motion_jacobian(Vector3::new(1.0, -2.0, theta), v, omega, 0.5);
        }
    }
    // The heading itself wraps: crossing +π lands just above −π.
    let p = motion(&Vector3::new(0.0, 0.0, PI - 0.01), 1.0, 0.04, 1.0);
    assert!((p[2] - (-PI + 0.03)).abs() < 1e-12, "{}", p[2]);
}

#[test]
fn the_process_model_is_continuous_as_omega_goes_to_zero() {
    let pose = Vector3::new(0.3, -1.2, 2.5);
    let (v, dt) = (1.5, 0.4);
    // Straight line at ω = 0, exactly.
    let straight = motion(&pose, v, 0.0, dt);
    let expect = Vector3::new(pose[0] + v * dt * 2.5f64.cos(), pose[1] + v * dt * 2.5f64.sin(), 2.5);
    assert!((straight - expect).abs().max() < 1e-15, "{straight} vs {expect}");
    // The exact arc (v/ω)(sin(θ+ωΔt) − sin θ), …, far from the branch point.
    for omega in [0.3, -1.1, 2.0] {
        let p = motion(&pose, v, omega, dt);
        let t1 = pose[2] + omega * dt;
        let arc = Vector3::new(
            pose[0] + v / omega * (t1.sin() - pose[2].sin()),
            pose[1] - v / omega * (t1.cos() - pose[2].cos()),
            wrap_angle(t1),
        );
        assert!((p - arc).abs().max() < 1e-12, "ω = {omega}: {p} vs {arc}");
    }
    // No jump: on a fine grid of ω through the branch point and through 0 the pose
    // changes by no more than its derivative allows. ∂(x, y)/∂ω is at most v dt²/2 per
    // unit ω; a jump of even 1e-15 m over a step of 1e-13 rad/s would break the bound.
    let omega_branch = 2e-4 / dt;
    let slope_bound = v * dt * dt / 2.0 * 1.01 + 1e-9;
    for centre in [omega_branch, -omega_branch, 0.0] {
        let step = 1e-13;
        let mut prev = motion(&pose, v, centre - 50.0 * step, dt);
        for k in -49..=50 {
            let now = motion(&pose, v, centre + k as f64 * step, dt);
            let jump = (now.fixed_rows::<2>(0) - prev.fixed_rows::<2>(0)).abs().max();
            assert!(jump <= slope_bound * step + 4e-16, "ω near {centre}: jump {jump:e} at step {k}");
            prev = now;
        }
        // And the values either side of the branch agree with the exact arc evaluated
        // at full precision from its series, to rounding.
        let w = centre + 1e-9;
        let p = motion(&pose, v, w, dt);
        let u = w * dt / 2.0;
        let sinc = 1.0 - u * u / 6.0;
        let chord = v * dt * sinc;
        let mid = pose[2] + u;
        let expect = Vector3::new(pose[0] + chord * mid.cos(), pose[1] + chord * mid.sin(), pose[2] + w * dt);
        assert!((p - expect).abs().max() < 1e-14, "ω = {w}: {p} vs {expect}");
    }
}

#[test]
fn process_noise_is_body_frame_noise_rotated_into_the_world() {
    let noise = NoiseConfig::default();
    let (v, dt) = (1.0, 0.5);
    let d: f64 = 0.5;
    let along = (noise.along_track * d).powi(2);
    let cross = (noise.cross_track * d).powi(2);
    let heading = (noise.heading_per_metre * d).powi(2);
    // Heading 0, straight: body frame = world frame.
    let r = process_noise(&noise, 0.0, v, 0.0, dt);
    let expect = Matrix3::from_diagonal(&Vector3::new(along, cross, heading));
    assert!((r - expect).abs().max() < 1e-18, "{r}");
    // Heading π/2: along-track is world y, cross-track world x.
    let r = process_noise(&noise, PI / 2.0, v, 0.0, dt);
    let expect = Matrix3::from_diagonal(&Vector3::new(cross, along, heading));
    assert!((r - expect).abs().max() < 1e-18, "{r}");
    // Turning adds heading_per_radian² · (ωΔt)² to the heading variance.
    let r = process_noise(&noise, 0.0, v, 0.8, dt);
    let extra = (noise.heading_per_radian * 0.4).powi(2);
    assert!((r[(2, 2)] - heading - extra).abs() < 1e-18);
    // Turning on the spot: no translation noise, only heading-per-radian noise.
    let r = process_noise(&noise, 1.0, 0.0, 0.8, dt);
    assert_eq!(r.fixed_view::<2, 2>(0, 0).abs().max(), 0.0);
    assert!((r[(2, 2)] - extra).abs() < 1e-18);
    // Symmetric (to rounding: the filter averages the two triangles) and PSD at any
    // heading; the trace is rotation-invariant.
    for k in 0..16 {
        let theta = -PI + k as f64 * 0.4;
        let r = process_noise(&noise, theta, v, 0.3, dt);
        assert!((r - r.transpose()).abs().max() < 1e-15 * r.abs().max());
        assert!(r.symmetric_eigenvalues().min() >= -1e-20);
        assert!((r.trace() - (along + cross + heading + (noise.heading_per_radian * 0.15).powi(2))).abs() < 1e-16);
    }
}

#[test]
fn measurement_jacobian_matches_central_differences() {
    let mut rng = Rng::new(3);
    let mut worst: f64 = 0.0;
    for k in 0..2000 {
        let pose =
            Vector3::new(uniform(&mut rng, -10.0, 10.0), uniform(&mut rng, -10.0, 10.0), uniform(&mut rng, -PI, PI));
        let range = uniform(&mut rng, 0.3, 8.0);
        // Every 4th case puts the landmark right on the bearing seam behind the robot.
        let angle = if k % 4 == 0 { pose[2] + PI + uniform(&mut rng, -1e-7, 1e-7) } else { uniform(&mut rng, -PI, PI) };
        let lm = Vector2::new(pose[0] + range * angle.cos(), pose[1] + range * angle.sin());
        let em = expected_measurement(&pose, &lm).unwrap();
        let x = [pose[0], pose[1], pose[2], lm[0], lm[1]];
        let numeric = central_difference(
            |s| {
                let z = expected_measurement(&Vector3::new(s[0], s[1], s[2]), &Vector2::new(s[3], s[4])).unwrap();
                vec![z.z_hat[0], z.z_hat[1]]
            },
            &x,
            &[1],
        );
        let analytic = DMatrix::from_fn(2, 5, |r, c| em.jacobian[(r, c)]);
        // Row by row: the range row (unit vectors) and the bearing row (1/r, and −1 for θ).
        for row in 0..2 {
            let e = rel_err(&analytic.rows(row, 1).clone_owned(), &numeric.rows(row, 1).clone_owned());
            worst = worst.max(e);
            assert!(e < TOL, "h_t row {row} at pose {pose:?}, landmark {lm:?}: rel err {e:e}");
        }
        assert!((em.q - range * range).abs() < 1e-9 * range * range);
        assert!((em.z_hat[0] - range).abs() < 1e-12 * range.max(1.0));
    }
    assert!(worst > 0.0);
}

#[test]
fn birth_jacobians_match_central_differences() {
    let mut rng = Rng::new(4);
    for _ in 0..2000 {
        let pose =
            Vector3::new(uniform(&mut rng, -10.0, 10.0), uniform(&mut rng, -10.0, 10.0), uniform(&mut rng, -PI, PI));
        let (r, phi) = (uniform(&mut rng, 0.1, 10.0), uniform(&mut rng, -PI, PI));
        let inv = inverse_measurement(&pose, r, phi);
        let gx_num = central_difference(
            |p| inverse_measurement(&Vector3::new(p[0], p[1], p[2]), r, phi).landmark.as_slice().to_vec(),
            pose.as_slice(),
            &[],
        );
        let gz_num =
            central_difference(|z| inverse_measurement(&pose, z[0], z[1]).landmark.as_slice().to_vec(), &[r, phi], &[]);
        let gx = DMatrix::from_fn(2, 3, |i, j| inv.g_x[(i, j)]);
        let gz = DMatrix::from_fn(2, 2, |i, j| inv.g_z[(i, j)]);
        let (ex, ez) = (rel_err(&gx, &gx_num), rel_err(&gz, &gz_num));
        assert!(ex < TOL, "G_x rel err {ex:e}");
        assert!(ez < TOL, "G_z rel err {ez:e}");
        // The θ column of G_x on its own (the identity columns dominate the scale above).
        let col = |m: &DMatrix<f64>| m.columns(2, 1).clone_owned();
        assert!(rel_err(&col(&gx), &col(&gx_num)) < TOL);
        // And the inverse really inverts the measurement.
        let em = expected_measurement(&pose, &inv.landmark).unwrap();
        assert!((em.z_hat[0] - r).abs() < 1e-12 * r.max(1.0));
        assert!(wrap_angle(em.z_hat[1] - phi).abs() < 1e-10, "{} vs {phi}", em.z_hat[1]);
    }
}

/// The filter's prediction and update use these models: Σxx⁺ = G Σxx Gᵀ + R with the
/// *numerical* G, and the update equals the dense textbook formula built from the
/// numerical H, to 1e-6 relative.
#[test]
fn the_filter_applies_the_jacobians_it_is_given() {
    let mut f = EkfSlam::new(Config::default()).unwrap();
    for (j, (r, b)) in [(1.5, 0.3), (2.0, -0.8), (2.5, 1.9), (1.2, -2.8)].into_iter().enumerate() {
        f.observe(&[Feature::known(r, b, j as u32)]).unwrap();
    }
    let mut rng = Rng::new(5);
    for step in 0..50 {
        let (v, omega, dt) = (uniform(&mut rng, 0.0, 1.0), uniform(&mut rng, -1.0, 1.0), 0.2);
        let pose = f.pose();
        let sxx = f.pose_covariance();
        let sigma_before = f.covariance();
        f.predict(v, omega, dt).unwrap();
        let g = central_difference(
            |p| motion(&Vector3::new(p[0], p[1], p[2]), v, omega, dt).as_slice().to_vec(),
            pose.as_slice(),
            &[2],
        );
        let g3 = Matrix3::from_fn(|r, c| g[(r, c)]);
        let expect = g3 * sxx * g3.transpose() + process_noise(&f.config().noise, pose[2], v, omega, dt);
        let e = (f.pose_covariance() - expect).abs().max() / expect.abs().max();
        assert!(e < TOL, "step {step}: Σxx rel err {e:e}");
        let sxm = f.covariance().view((0, 3), (3, f.dim() - 3)).clone_owned();
        let expect = DMatrix::from_fn(3, 3, |r, c| g3[(r, c)]) * sigma_before.view((0, 3), (3, f.dim() - 3));
        assert!((&sxm - &expect).abs().max() / expect.abs().max() < TOL, "step {step}: Σxm");

        // One observation of a landmark, against the dense formula with numerical H.
        let j = step % 4;
        let sigma = f.covariance();
        let mu = f.mean().to_vec();
        let n = f.dim();
        let l = 3 + 2 * j;
        let hm = central_difference(
            |s| {
                let z = expected_measurement(&Vector3::new(s[0], s[1], s[2]), &Vector2::new(s[3], s[4])).unwrap();
                vec![z.z_hat[0], z.z_hat[1]]
            },
            &[mu[0], mu[1], mu[2], mu[l], mu[l + 1]],
            &[1],
        );
        let mut h = DMatrix::zeros(2, n);
        for (c, col) in [0, 1, 2, l, l + 1].into_iter().enumerate() {
            h[(0, col)] = hm[(0, c)];
            h[(1, col)] = hm[(1, c)];
        }
        let em = expected_measurement(&Vector3::new(mu[0], mu[1], mu[2]), &Vector2::new(mu[l], mu[l + 1])).unwrap();
        let z = Vector2::new(em.z_hat[0] + uniform(&mut rng, -0.1, 0.1), em.z_hat[1] + uniform(&mut rng, -0.05, 0.05));
        let q = f.config().noise.measurement_covariance();
        let s = &h * &sigma * h.transpose() + DMatrix::from_fn(2, 2, |r, c| q[(r, c)]);
        let s_inv = s.clone().try_inverse().unwrap();
        let k = &sigma * h.transpose() * &s_inv;
        let nu = DMatrix::from_column_slice(2, 1, &[z[0] - em.z_hat[0], wrap_angle(z[1] - em.z_hat[1])]);
        let mu_expect = DMatrix::from_column_slice(n, 1, &mu) + &k * &nu;
        let sigma_expect = &sigma - &k * &h * &sigma;
        let events = f.observe(&[Feature::known(z[0], z[1], j as u32)]).unwrap();
        let ekf_slam::Event::Matched { nis, .. } = events[0] else { panic!("{events:?}") };
        let nis_expect = (nu.transpose() * &s_inv * &nu)[(0, 0)];
        assert!((nis - nis_expect).abs() < TOL * nis_expect.max(1e-3), "NIS {nis} vs {nis_expect}");
        let dmu = DMatrix::from_column_slice(n, 1, f.mean()) - DMatrix::from_column_slice(n, 1, &mu);
        let dmu_expect = &mu_expect - DMatrix::from_column_slice(n, 1, &mu);
        assert!((&dmu - &dmu_expect).abs().max() / dmu_expect.abs().max() < TOL, "step {step}: Δμ");
        let dsig = f.covariance() - &sigma;
        let dsig_expect = &sigma_expect - &sigma;
        let e = (&dsig - &dsig_expect).abs().max() / dsig_expect.abs().max();
        assert!(e < TOL, "step {step}: ΔΣ rel err {e:e}");
        let _ = Matrix2::<f64>::identity();
    }
}
