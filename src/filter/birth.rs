//! Birth (D2) and retirement: a landmark enters the state by inverting its first
//! measurement, Σjj = Gx Σxx Gxᵀ + Gz Q Gzᵀ and Σj• = Gx Σx•, two rows appended to Σ;
//! it leaves by deleting its two rows and columns.

use nalgebra::{Matrix2x3, Vector2, Vector3};

use super::models::inverse_measurement;
use super::{landmark_index, linearization, EkfSlam, Event, Landmark, Linearization, Result, SlamError};

impl EkfSlam {
    /// Creates a landmark from a feature by inverting the measurement at the current
    /// pose: Σjj = Gx Σxx Gxᵀ + Gz Q Gzᵀ, Σj• = Gx Σx•. Appends two rows to Σ.
    pub(super) fn birth(&mut self, id: u32, z: &Vector2<f64>, associated: bool) -> Event {
        let n = self.dim();
        let inv = inverse_measurement(&self.pose(), z[0], z[1]);
        // In invariant coordinates the newborn's error is ζ_p + G_z δz: Gx = (I₂, 0).
        let gx: Matrix2x3<f64> = match self.config.linearization {
            Linearization::RightInvariant => linearization::invariant_birth_pose_jacobian(),
            _ => inv.g_x,
        };
        let sjj = gx * self.pose_block() * gx.transpose()
            + inv.g_z * self.config.noise.measurement_covariance() * inv.g_z.transpose();
        // Σj• = Gx Σx•, computed into scratch before the buffer grows.
        self.scratch.p.clear();
        self.scratch.p.resize(2 * n, 0.0);
        for j in 0..n {
            let col = Vector3::new(self.sigma.get(0, j), self.sigma.get(1, j), self.sigma.get(2, j));
            let c = gx * col;
            self.scratch.p[j] = c[0];
            self.scratch.p[n + j] = c[1];
        }
        let off = 0.5 * (sjj[(0, 1)] + sjj[(1, 0)]);
        // Geometric growth capped at the largest Σ max_landmarks allows. A failed
        // reservation (out of memory) is left to push_row, which then grows by itself.
        let _ = self.sigma.try_reserve_rows_capped(2, landmark_index(self.config.max_landmarks));
        let row0 = self.scratch.p[..n].iter().copied().chain([sjj[(0, 0)]]);
        self.sigma.push_row(row0);
        let row1 = self.scratch.p[n..2 * n].iter().copied().chain([off, sjj[(1, 1)]]);
        self.sigma.push_row(row1);
        self.mu.extend_from_slice(inv.landmark.as_slice());
        self.landmarks.push(Landmark {
            id,
            existence: self.config.association.existence_initial,
            associated,
            first_estimate: inv.landmark,
        });
        self.next_auto_id = self.next_auto_id.max(id.saturating_add(1));
        self.entries_touched += (4 * n + 4) as u64;
        Event::Born { landmark: id }
    }

    /// Deletes landmark `slot`: its two entries of μ and its two rows and columns of Σ.
    /// Later landmarks move down one slot; ids are unchanged.
    pub(super) fn retire_slot(&mut self, slot: usize) -> u32 {
        let l = landmark_index(slot);
        self.sigma.remove_pair(l);
        self.mu.drain(l..l + 2);
        let id = self.landmarks.remove(slot).id;
        let n = self.dim();
        self.entries_touched += (n * n - l * l) as u64;
        id
    }

    /// Deletes the landmark with this id: its entries of μ and its rows and columns of
    /// Σ. Later landmarks move down one slot; ids are unchanged.
    ///
    /// # Errors
    /// [`SlamError::UnknownLandmark`] if no landmark has this id (filter unchanged).
    pub fn retire_landmark(&mut self, id: u32) -> Result<()> {
        let slot = self.index_of(id).ok_or(SlamError::UnknownLandmark { id })?;
        self.retire_slot(slot);
        Ok(())
    }
}
