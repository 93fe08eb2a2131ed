//! The χ² functions both modules export (`chi2Quantile`, `gateProbability`), written once
//! as a macro that each module's crate calls: an export defined in this rlib would land
//! in every module that links it, whether it asked for it or not.

/// Defines the exports `chi2Quantile(dof, p)` and `gateProbability(gate)` in the calling
/// crate (which must depend on `wasm-bindgen`), over the core's
/// [`chi2_quantile`](ekf_slam::stats::chi2_quantile) and
/// [`chi2_2_probability`](ekf_slam::labs::chi2_2_probability).
#[macro_export]
macro_rules! chi2_exports {
    () => {
        /// The χ²(`dof`) quantile of `p`: the t with P(χ²(dof) ≤ t) = p (0 for p = 0,
        /// Infinity for p = 1; NaN for a dof that is not positive or a p outside [0, 1]).
        /// A widget's 95 % ellipse of a 2 × 2 covariance C is {d : dᵀ C⁻¹ d ≤
        /// chi2Quantile(2, 0.95)}.
        #[::wasm_bindgen::prelude::wasm_bindgen(js_name = chi2Quantile)]
        pub fn chi2_quantile(dof: f64, p: f64) -> f64 {
            ::ekf_slam::stats::chi2_quantile(dof, p)
        }

        /// The probability whose χ²(2) quantile is `gate`, P(χ²(2) ≤ γ) = 1 − e^(−γ/2): the
        /// share of a correct association's innovations that a gate γ_gate lets through.
        #[::wasm_bindgen::prelude::wasm_bindgen(js_name = gateProbability)]
        pub fn gate_probability(gate: f64) -> f64 {
            ::ekf_slam::labs::chi2_2_probability(gate)
        }
    };
}
