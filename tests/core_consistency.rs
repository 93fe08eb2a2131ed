//! Consistency (D6): with the truth drawn from exactly the noise the filter assumes, the
//! mean pose NEES of 40 Monte-Carlo runs stays inside the two-sided 95% χ² band, and the
//! NIS averages its 2 degrees of freedom.

mod common;

use common::gauss;
use common::Rng;

use ekf_slam::filter::consistency::{inside_fraction, mean_chi2_band};
use ekf_slam::filter::models::{expected_measurement, motion, process_noise_body};
use ekf_slam::math::wrap_angle;
use ekf_slam::{Config, EkfSlam, Event, Feature};
use nalgebra::{Vector2, Vector3};

#[test]
fn mean_nees_of_forty_runs_stays_in_the_band() {
    let runs = 40;
    let steps = 150;
    let config = Config::default();
    let noise = config.noise;
    let beacons: Vec<Vector2<f64>> = (0..6)
        .map(|k| 2.5 * Vector2::new((k as f64 * 1.1).cos(), (k as f64 * 1.1).sin()) + Vector2::new(1.0, 1.0))
        .collect();
    let (v, omega, dt) = (0.5, 0.3, 0.2);
    let mut nees_sum = vec![0.0; steps];
    let (mut nis_sum, mut nis_count) = (0.0, 0usize);
    for run in 0..runs {
        let mut rng = Rng::new(100 + run as u64);
        let mut f = EkfSlam::new(config.clone()).unwrap();
        // The initial pose is drawn from the prior the filter starts with.
        let p0 = config.initial_covariance;
        let mut truth = Vector3::new(
            p0[(0, 0)].sqrt() * gauss(&mut rng),
            p0[(1, 1)].sqrt() * gauss(&mut rng),
            p0[(2, 2)].sqrt() * gauss(&mut rng),
        );
        for nees in nees_sum.iter_mut() {
            // Truth: the exact arc plus body-frame noise with the variances of R_t.
            let (body, rot) = process_noise_body(&noise, truth[2], v, omega, dt);
            let nominal = motion(&truth, v, omega, dt);
            let e = rot * Vector2::new(body[0].sqrt() * gauss(&mut rng), body[1].sqrt() * gauss(&mut rng));
            truth = Vector3::new(
                nominal[0] + e[0],
                nominal[1] + e[1],
                wrap_angle(nominal[2] + body[2].sqrt() * gauss(&mut rng)),
            );
            f.predict(v, omega, dt).unwrap();
            let frame: Vec<Feature> = beacons
                .iter()
                .enumerate()
                .filter_map(|(id, b)| {
                    let em = expected_measurement(&truth, b).unwrap();
                    (em.z_hat[0] > 0.5 && em.z_hat[0] < 4.0).then(|| {
                        Feature::known(
                            em.z_hat[0] + noise.sigma_r * gauss(&mut rng),
                            wrap_angle(em.z_hat[1] + noise.sigma_phi * gauss(&mut rng)),
                            id as u32,
                        )
                    })
                })
                .collect();
            for e in f.observe(&frame).unwrap() {
                if let Event::Matched { nis, .. } = e {
                    nis_sum += nis;
                    nis_count += 1;
                }
            }
            *nees += f.nees(&truth).unwrap();
        }
    }
    let mean: Vec<f64> = nees_sum.iter().map(|s| s / runs as f64).collect();
    let band = mean_chi2_band(runs, 3, 0.95);
    let inside = inside_fraction(&mean, band);
    let average = mean.iter().sum::<f64>() / steps as f64;
    eprintln!("band [{:.3}, {:.3}], {:.0}% of steps inside, average NEES {average:.3}", band.0, band.1, 100.0 * inside);
    // A consistent filter is inside 95% of the time; allow for the EKF's mild optimism.
    assert!(inside >= 0.85, "only {:.0}% of steps inside [{:.3}, {:.3}]", 100.0 * inside, band.0, band.1);
    assert!(average > band.0 && average < band.1, "average NEES {average}");
    // NIS: χ²(2), mean 2. Over thousands of updates the sample mean is within a few percent.
    let nis_mean = nis_sum / nis_count as f64;
    assert!(nis_count > 5000, "{nis_count}");
    assert!((nis_mean - 2.0).abs() < 0.15, "mean NIS {nis_mean} over {nis_count} updates");
}
