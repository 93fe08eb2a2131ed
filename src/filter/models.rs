//! The chapter's models: the exact-arc velocity motion model (D1), the range–bearing
//! measurement (D3) and its inverse (D2), each with its Jacobians.
//!
//! These are pure functions of their linearization points. The filter decides *where*
//! to evaluate them (that choice is the linearization seam of
//! [`Linearization`](crate::filter::Linearization)); nothing here reads filter state.

use nalgebra::{Matrix2, Matrix2x3, Matrix3, Rotation2, Vector2, Vector3};

use crate::math::{atan2, cos, sin, sinc, wrap_angle};

/// The noise the filter assumes (and the simulator draws): body-frame odometry noise
/// per metre travelled and per radian turned, and range–bearing sensor noise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseConfig {
    /// Along-track standard deviation per metre travelled (m/m).
    pub along_track: f64,
    /// Cross-track standard deviation per metre travelled (m/m).
    pub cross_track: f64,
    /// Heading standard deviation per metre travelled (rad/m).
    pub heading_per_metre: f64,
    /// Heading standard deviation per radian turned (rad/rad).
    pub heading_per_radian: f64,
    /// Range standard deviation σ_r (m).
    pub sigma_r: f64,
    /// Bearing standard deviation σ_φ (rad).
    pub sigma_phi: f64,
}

impl Default for NoiseConfig {
    /// A filter's default: 2 cm/m along track, 1 cm/m across, 0.08 rad/m and 0.02 rad/rad
    /// of heading, and the chapter's sensor, σ_r = 0.1 m, σ_φ = 0.05 rad. The chapter's
    /// apartment (`WorldConfig::default()`) has its own, calibrated odometry noise, which
    /// its labs' filters assume.
    fn default() -> Self {
        NoiseConfig {
            along_track: 0.02,
            cross_track: 0.01,
            heading_per_metre: 0.08,
            heading_per_radian: 0.02,
            sigma_r: 0.1,
            sigma_phi: 0.05,
        }
    }
}

impl NoiseConfig {
    /// Q = diag(σ_r², σ_φ²).
    pub fn measurement_covariance(&self) -> Matrix2<f64> {
        Matrix2::new(self.sigma_r.powi(2), 0.0, 0.0, self.sigma_phi.powi(2))
    }
}

/// The pose increment δ(u, θ) of the exact arc for control (v, ω) over dt.
///
/// Written with the half-angle identity `sin(θ+Δ) − sin θ = 2 cos(θ+Δ/2) sin(Δ/2)` so
/// that the straight-line limit ω → 0 is the same formula ([`sinc`] is continuous):
/// there is no threshold at which the model switches and jumps.
pub fn motion_increment(theta: f64, v: f64, omega: f64, dt: f64) -> Vector3<f64> {
    let dtheta = omega * dt;
    let half = 0.5 * dtheta;
    let chord = v * dt * sinc(half);
    let mid = theta + half;
    Vector3::new(chord * cos(mid), chord * sin(mid), dtheta)
}

/// The pose after one step of the exact arc, heading wrapped to (−π, π].
pub fn motion(pose: &Vector3<f64>, v: f64, omega: f64, dt: f64) -> Vector3<f64> {
    let d = motion_increment(pose[2], v, omega, dt);
    Vector3::new(pose[0] + d[0], pose[1] + d[1], wrap_angle(pose[2] + d[2]))
}

/// G_x = I₃ + g_t, the motion Jacobian with respect to the pose.
///
/// The only non-trivial entries are ∂x'/∂θ = (v/ω)(cos(θ+ωΔt) − cos θ) = −δ_y and
/// ∂y'/∂θ = (v/ω)(sin(θ+ωΔt) − sin θ) = δ_x — the chapter's signs, which are the
/// opposite of Thrun's Table 10.1.
pub fn motion_jacobian(theta: f64, v: f64, omega: f64, dt: f64) -> Matrix3<f64> {
    let d = motion_increment(theta, v, omega, dt);
    Matrix3::new(1.0, 0.0, -d[1], 0.0, 1.0, d[0], 0.0, 0.0, 1.0)
}

/// R_t: body-frame noise (along track, cross track, heading), rotated into the world
/// frame by the heading of the chord, θ + ωΔt/2.
///
/// Standard deviations grow with the distance travelled d = |v|Δt and the angle turned
/// |ω|Δt; the two heading terms are independent, so their variances add.
pub fn process_noise(noise: &NoiseConfig, theta: f64, v: f64, omega: f64, dt: f64) -> Matrix3<f64> {
    let (body, rotation) = process_noise_body(noise, theta, v, omega, dt);
    let r = rotation.matrix();
    let mut world = Matrix3::zeros();
    let xy = r * Matrix2::new(body[0], 0.0, 0.0, body[1]) * r.transpose();
    world.fixed_view_mut::<2, 2>(0, 0).copy_from(&xy);
    world[(2, 2)] = body[2];
    world
}

/// The body-frame variances (along, cross, heading) of one step and the rotation that
/// takes the body frame into the world. Shared by the filter's R_t and the simulator,
/// which draws its noise in the body frame from exactly these variances.
pub fn process_noise_body(
    noise: &NoiseConfig,
    theta: f64,
    v: f64,
    omega: f64,
    dt: f64,
) -> (Vector3<f64>, Rotation2<f64>) {
    let distance = (v * dt).abs();
    let turned = (omega * dt).abs();
    let along = (noise.along_track * distance).powi(2);
    let cross = (noise.cross_track * distance).powi(2);
    let heading = (noise.heading_per_metre * distance).powi(2) + (noise.heading_per_radian * turned).powi(2);
    let mid = theta + 0.5 * omega * dt;
    let rotation = Rotation2::from_matrix_unchecked(Matrix2::new(cos(mid), -sin(mid), sin(mid), cos(mid)));
    (Vector3::new(along, cross, heading), rotation)
}

/// A landmark's expected measurement and the 2×5 Jacobian h_t with respect to
/// (x, y, θ, m_x, m_y), evaluated at a pose and a landmark position.
#[derive(Debug, Clone, Copy)]
pub struct ExpectedMeasurement {
    /// ẑ = (√q, atan2(δ_y, δ_x) − θ) with the bearing wrapped to (−π, π].
    pub z_hat: Vector2<f64>,
    /// Columns 0..3: ∂ẑ/∂pose; columns 3..5: ∂ẑ/∂landmark (which is −∂ẑ/∂(x, y)).
    pub jacobian: nalgebra::Matrix2x5<f64>,
    /// q = δᵀδ, the squared range.
    pub q: f64,
}

/// Smallest squared range for which the measurement is differentiable. A landmark
/// closer than 1 µm to the robot has no defined bearing.
pub const MIN_SQUARED_RANGE: f64 = 1e-12;

/// ẑ and h_t at a pose and landmark, or `None` when the landmark sits on the robot.
pub fn expected_measurement(pose: &Vector3<f64>, landmark: &Vector2<f64>) -> Option<ExpectedMeasurement> {
    let dx = landmark[0] - pose[0];
    let dy = landmark[1] - pose[1];
    let q = dx * dx + dy * dy;
    if !q.is_finite() || q < MIN_SQUARED_RANGE {
        return None;
    }
    let r = q.sqrt();
    let z_hat = Vector2::new(r, wrap_angle(atan2(dy, dx) - pose[2]));
    #[rustfmt::skip]
    let jacobian = nalgebra::Matrix2x5::new(
        -dx / r, -dy / r,  0.0,  dx / r, dy / r,
         dy / q, -dx / q, -1.0, -dy / q, dx / q,
    );
    Some(ExpectedMeasurement { z_hat, jacobian, q })
}

/// The innovation z − ẑ with its bearing wrapped to (−π, π].
pub fn innovation(z: &Vector2<f64>, z_hat: &Vector2<f64>) -> Vector2<f64> {
    Vector2::new(z[0] - z_hat[0], wrap_angle(z[1] - z_hat[1]))
}

/// The inverse measurement of D2: a landmark position from a pose and a feature (r, φ),
/// with G_x = ∂m/∂pose (2×3) and G_z = ∂m/∂(r, φ) (2×2).
#[derive(Debug, Clone, Copy)]
pub struct InverseMeasurement {
    /// m = (x + r cos α, y + r sin α), α = φ + θ.
    pub landmark: Vector2<f64>,
    /// G_x = ∂m/∂(x, y, θ).
    pub g_x: Matrix2x3<f64>,
    /// G_z = ∂m/∂(r, φ).
    pub g_z: Matrix2<f64>,
}

/// The landmark a feature (r, φ) seen from `pose` puts in the world, with both Jacobians
/// (D2, steps 1 and 2). Defined for every input; the filter checks the result is finite.
pub fn inverse_measurement(pose: &Vector3<f64>, range: f64, bearing: f64) -> InverseMeasurement {
    let alpha = bearing + pose[2];
    let (s, c) = (sin(alpha), cos(alpha));
    InverseMeasurement {
        landmark: Vector2::new(pose[0] + range * c, pose[1] + range * s),
        g_x: Matrix2x3::new(1.0, 0.0, -range * s, 0.0, 1.0, range * c),
        g_z: Matrix2::new(c, -range * s, s, range * c),
    }
}
