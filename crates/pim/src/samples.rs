//! The Monte Carlo belief: `N_smp` joint draws of (defects, board offset), each stored as its
//! distinct disc centres, scored against candidate offsets without allocating.
//!
//! Most draws have straight pins only, so all their centres coincide: they are kept in a dense
//! array of single centres (one distance check each); the rest keep their distinct centres in
//! a compressed row layout.

use nalgebra::Vector2;
use rand::Rng;

use crate::geometry::enclosing_circle;
use crate::{DefectModel, PerceptionModel, PinGeometry};

/// The score of one candidate offset against the surviving draws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Score {
    /// Draws under which the offset inserts.
    pub(crate) feasible: u32,
    /// Sum over draws of the soft depth `max((c^2 - D^2) / (4 c^2), -1)`, `D` the largest
    /// distance to a centre: positive inside, rising towards the deepest point.
    pub(crate) depth_sum: f64,
}

/// The surviving draws.
#[derive(Debug, Clone)]
pub(crate) struct SampleSet {
    clearance_sq: f64,
    drawn: usize,
    single_centres: Vec<Vector2<f64>>,
    single_offsets: Vec<Vector2<f64>>,
    multi_starts: Vec<usize>,
    multi_centres: Vec<Vector2<f64>>,
    multi_offsets: Vec<Vector2<f64>>,
    multi_fits: Vec<Vector2<f64>>,
}

impl SampleSet {
    /// `count` joint draws from the defect and perception models.
    pub(crate) fn draw<R: Rng>(
        geometry: &PinGeometry,
        defects: &DefectModel,
        perception: &PerceptionModel,
        count: usize,
        rng: &mut R,
    ) -> Self {
        let c = geometry.clearance_m();
        let mut set = Self {
            clearance_sq: c * c,
            drawn: count,
            single_centres: Vec::with_capacity(count),
            single_offsets: Vec::with_capacity(count),
            multi_starts: vec![0],
            multi_centres: Vec::new(),
            multi_offsets: Vec::new(),
            multi_fits: Vec::new(),
        };
        let mut tips = Vec::with_capacity(defects.pin_count());
        let mut centres = Vec::with_capacity(defects.pin_count());
        let mut distinct: Vec<Vector2<f64>> = Vec::with_capacity(defects.pin_count());
        for _ in 0..count {
            defects.sample_into(rng, &mut tips);
            let offset = perception.sample(rng);
            geometry.centres_into(&tips, offset, &mut centres);
            distinct.clear();
            for t in &centres {
                if !distinct.contains(t) {
                    distinct.push(*t);
                }
            }
            if let [only] = distinct.as_slice() {
                set.single_centres.push(*only);
                set.single_offsets.push(offset);
            } else {
                set.multi_centres.extend_from_slice(&distinct);
                set.multi_starts.push(set.multi_centres.len());
                set.multi_offsets.push(offset);
                set.multi_fits.push(enclosing_circle(&distinct).0);
            }
        }
        set
    }

    /// Draws made at the start.
    pub(crate) fn drawn(&self) -> usize {
        self.drawn
    }

    /// Draws still consistent with every failure.
    pub(crate) fn alive(&self) -> usize {
        self.single_centres.len() + self.multi_fits.len()
    }

    /// The deepest offset of surviving draw `index` (`< alive()`).
    pub(crate) fn fit(&self, index: usize) -> Vector2<f64> {
        let singles = self.single_centres.len();
        if index < singles {
            self.single_centres[index]
        } else {
            self.multi_fits[index - singles]
        }
    }

    /// The board offsets of the surviving draws.
    pub(crate) fn board_offsets(&self) -> impl Iterator<Item = &Vector2<f64>> {
        self.single_offsets.iter().chain(&self.multi_offsets)
    }

    /// Scores `u` against every surviving draw; adds the centre checks made to `checks`.
    pub(crate) fn score(&self, u: Vector2<f64>, checks: &mut u64) -> Score {
        let c2 = self.clearance_sq;
        let inv = 1.0 / (4.0 * c2);
        let mut feasible = 0u32;
        let mut depth_sum = 0.0;
        for t in &self.single_centres {
            let d2 = (u - t).norm_squared();
            feasible += u32::from(d2 <= c2);
            depth_sum += ((c2 - d2) * inv).max(-1.0);
        }
        for w in self.multi_starts.windows(2) {
            let d2 = self.multi_centres[w[0]..w[1]]
                .iter()
                .map(|t| (u - t).norm_squared())
                .fold(0.0, f64::max);
            feasible += u32::from(d2 <= c2);
            depth_sum += ((c2 - d2) * inv).max(-1.0);
        }
        *checks += (self.single_centres.len() + self.multi_centres.len()) as u64;
        Score { feasible, depth_sum }
    }

    /// Removes the draws under which `u` would have inserted (it failed); adds the centre
    /// checks made to `checks`.
    pub(crate) fn remove_feasible(&mut self, u: Vector2<f64>, checks: &mut u64) {
        let c2 = self.clearance_sq;
        let mut keep = Vec::with_capacity(self.single_centres.len());
        for t in &self.single_centres {
            *checks += 1;
            keep.push((u - t).norm_squared() > c2);
        }
        let mut flags = keep.iter();
        self.single_offsets.retain(|_| flags.next().copied().unwrap_or(true));
        let mut flags = keep.iter();
        self.single_centres.retain(|_| flags.next().copied().unwrap_or(true));

        let (mut starts, mut centres) = (vec![0], Vec::with_capacity(self.multi_centres.len()));
        let (mut offsets, mut fits) = (Vec::new(), Vec::new());
        for (s, w) in self.multi_starts.windows(2).enumerate() {
            let ts = &self.multi_centres[w[0]..w[1]];
            let mut inserts = true;
            for t in ts {
                *checks += 1;
                if (u - t).norm_squared() > c2 {
                    inserts = false;
                    break;
                }
            }
            if !inserts {
                centres.extend_from_slice(ts);
                starts.push(centres.len());
                offsets.push(self.multi_offsets[s]);
                fits.push(self.multi_fits[s]);
            }
        }
        self.multi_starts = starts;
        self.multi_centres = centres;
        self.multi_offsets = offsets;
        self.multi_fits = fits;
    }
}
