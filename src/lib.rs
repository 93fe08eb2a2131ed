//! # ekf-slam
//!
//! The EKF-SLAM filter of the textbook chapter "The SLAM Problem and EKF SLAM",
//! written once in Rust and run natively and, compiled to WebAssembly, by the
//! chapter's browser widgets.
//!
//! ## Notation
//!
//! | symbol | here | meaning |
//! | --- | --- | --- |
//! | μ = [x y θ \| m₁ₓ m₁ᵧ \| …] | [`EkfSlam::mean`] | pose, then every landmark; dim = 3 + 2N |
//! | Σ | [`EkfSlam::covariance`] | the joint covariance, blocks Σxx, Σxm, Σmm |
//! | `landmark_index(j)` | [`filter::landmark_index`] | 3 + 2j, landmark j's first row in μ and Σ |
//! | G_x, R_t | [`filter::models::motion_jacobian`], [`filter::models::process_noise`] | motion Jacobian and process noise (D1) |
//! | h_t (2×5), Q | [`filter::models::expected_measurement`] | range–bearing Jacobian over (x, y, θ, mₓ, mᵧ) (D3) |
//! | G_x, G_z (birth) | [`filter::models::inverse_measurement`] | Jacobians of the inverse measurement (D2) |
//! | π_k, γ_gate, χ²_new | [`EkfSlam::gate`], [`EkfSlam::new_threshold`] | Mahalanobis distance and χ²(2) gates (D5) |
//! | o_j | [`EkfSlam::existence`] | existence log-odds (D5) |
//! | ε | [`EkfSlam::nees`] | pose NEES (D6) |
//!
//! Angles are radians, bearings are measured from the robot's heading and every angle
//! the filter stores or returns is wrapped to (−π, π].
//!
//! ## Memory layout
//!
//! μ is a `Vec<f64>` in the order above. Σ is stored once, as its **packed lower
//! triangle, row by row**: entry (i, j), i ≥ j, lives at `i(i+1)/2 + j`
//! ([`filter::PackedSymmetric`]). The update writes one triangle, so it moves half the
//! bytes of a dense matrix; every read mirrors it, so Σ is exactly symmetric by
//! construction; a birth appends two rows and no existing entry changes its offset
//! (the buffer's capacity grows geometrically, capped at `max_landmarks`, so births are
//! amortised O(N)). Σ's buffer is the only O(N²) allocation the filter owns.
//!
//! ## Linearization
//!
//! [`filter::Linearization`] chooses where the Jacobians are evaluated: at the current
//! estimate (`Standard`), at first estimates (`FirstEstimates`), or in the
//! right-invariant error coordinates ζ of SE₁₊ₙ(2), where the truth is exp(ζ)·X̂
//! (`RightInvariant`). For the invariant filter the packed storage holds Cov(ζ) and
//! every covariance accessor maps it back, Σ = T Σ_ζ Tᵀ ([`filter::linearization`]).
//!
//! ## The covariance invariant
//!
//! After every call that succeeds, Σ (as stored) is symmetric positive semi-definite
//! within a stated tolerance; after every call that fails, the filter is bit-identical and
//! the error names the problem. Symmetry holds by construction (one triangle is stored).
//! Definiteness is checked scale-free, on the correlation matrix R = D^(-1/2) Σ D^(-1/2)
//! (D = diag Σ), by [`filter::psd::check`] and [`EkfSlam::check_covariance`]: every entry
//! finite, every variance ≥ 0, a row without variance zero, and λ_min(R) ≥ −τ with
//! τ = [`filter::psd::TOLERANCE`] = 10⁻⁹, decided by a Cholesky factorization of R + τI
//! over one packed copy of the triangle (n³/6 operations). τ is far above rounding (the
//! chapter's labs keep λ_min(R) ≥ 1.6 × 10⁻⁴; the hostile fuzz of `tests/core_invariant.rs`
//! stays above −1.2 × 10⁻¹¹) and far below a real violation (a correlation above one, a
//! negative variance: the textbook update on the ill-conditioned Σ reaches −1).
//!
//! How it is kept:
//! - [`EkfSlam::from_state`] checks everything, Σ's invariant included, before it builds
//!   a filter;
//! - inputs outside physical sense are refused before anything changes: speeds beyond
//!   [`Config::max_speed`], turn rates beyond [`Config::max_turn_rate`], ranges beyond
//!   [`Config::max_measurement_range`], positions beyond [`Config::max_position`], sensor
//!   noise below [`filter::MIN_SENSOR_SIGMA`];
//! - the correction uses the textbook form Σ − K(ΣHᵀ)ᵀ when O(n) bounds computed from the
//!   new variances show it is safe (always, in the chapter's scenarios: their results are
//!   unchanged bit for bit), else the Joseph form (I − KH) Σ (I − KH)ᵀ + KQKᵀ, itself a
//!   symmetric low-rank sweep, and when even that cannot be trusted the posterior is
//!   checked, or the observation dropped (`Event::Rejected` with nis ∞) rather than
//!   half-applied. See `EkfSlam::plan_covariance_correction` in `filter/correct.rs`.
//!
//! ## Where the model knowingly differs from the chapter's listing
//!
//! A reader holding the chapter should not be surprised by these; each is deliberate.
//!
//! | what | the chapter | here | why |
//! | --- | --- | --- | --- |
//! | R_t's world frame | body-frame noise rotated by the heading at the start of the step, θ | rotated by the chord heading θ + ωΔt/2 (`models::process_noise_body`) | a step's displacement is the chord of its arc, which points along θ + ωΔt/2, so that is what along-track and cross-track are along and across; the simulator draws its noise in this frame, which makes R_t exactly the covariance of the noise it applies. On a straight step the two agree |
//! | heading noise, per metre d and per radian turned α | the two standard deviations add: σ_θ = k_m d + k_r α | the two variances add: σ_θ² = (k_m d)² + (k_r α)² | the two sources are independent; adding standard deviations treats them as perfectly correlated and overstates the heading noise of every step that both drives and turns (by up to √2 in σ_θ). The simulator draws from the same variance |
//! | ranking a bare feature's hypotheses | j = argmin π_k | argmin of π_k + log det S_k over the gated landmarks (`AssociationConfig::use_log_det`, on by default) | D5 step 2: it is the maximum-likelihood rule, and it keeps a fresh landmark's wide, shallow gate from winning against a mature landmark that is closer |
//! | one landmark, one feature per frame | every landmark is a hypothesis for every feature | a landmark already matched in this frame is no hypothesis for its later bare features | a frame sees each landmark at most once, so a second match would pull it towards a different object |
//! | existence log-odds | o_j += Δ⁺ without bound | capped at `existence_max` | a landmark seen for a long time is still retired after a bounded number of misses once it is gone |
//! | "expected in view" | inside the range and the field of view | inside them by `view_margin_range` and `view_margin_angle` | near the edges the pose's uncertainty, not the landmark, decides whether it was in view: a miss there is no evidence against it |
//! | promotion from the provisional list | after n_prom consistent sightings | after `promote_after` sightings, each within γ_gate of the candidate's fused position, within `candidate_window` frames of the first | clutter that happens to recur in one place over a long time is not promoted, and the list stays short |
//!
//! ## Errors
//!
//! Every fallible call returns [`filter::SlamError`] and, when it does, has changed
//! nothing: inputs are validated before the state is written. No input panics (the fuzz
//! of `tests/core_invariant.rs` and `tests/node/fuzz.test.mjs` checks it).

#![warn(missing_docs)]
// Numerical kernels index several arrays by one loop variable; iterator chains would hide the math.
#![allow(clippy::needless_range_loop)]

pub mod filter;
pub mod labs;
pub mod math;
pub mod sim;
pub mod stats;
pub mod utias;

pub use filter::{Candidate, Config, EkfSlam, Event, Feature, SlamError};

/// The README's Rust quick start, compiled and run as a doctest (`cargo test --doc`).
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeQuickStart;
