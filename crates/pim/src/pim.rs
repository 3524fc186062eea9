//! The probabilistic inference module: the next socket offset maximises the Monte Carlo
//! success probability given the failed attempts, found by CMA-ES.

use nalgebra::Vector2;
use pintwin_cmaes::{Bounds, Cmaes, CmaesOptions};
use pintwin_core::{BoardSpec, ComponentSpec, PimParams};
use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::samples::SampleSet;
use crate::{Attempt, DefectModel, GoalProposer, PerceptionModel, PimError, PinGeometry, Proposal};

/// Draws whose deepest offsets are tried as CMA-ES start points (besides the perceived pose).
const START_CANDIDATES: usize = 8;
/// Weight of the soft depth term in the objective; below 1 so the exact count always ranks
/// first and the depth only breaks ties (it steers CMA-ES across the count's plateaus).
const DEPTH_WEIGHT: f64 = 0.5;

/// The PIM of one component instance in one board placement.
///
/// At construction it draws `N_smp` joint samples of (bent pins from the component's
/// [`pintwin_core::DefectPrior`], board XY offset from `N(0, diag(Sigma_x^2, Sigma_y^2))`).
/// A failed attempt removes the draws under which it would have inserted. A proposal runs
/// CMA-ES (`N_gen` generations of `N_pop`, `N_elite` parents) over the socket XY offset,
/// maximising the number of surviving draws that insert (ties broken by a soft depth), started
/// from the best of the perceived pose and the deepest offsets of a few surviving draws.
#[derive(Debug, Clone)]
pub struct Pim {
    params: PimParams,
    samples: SampleSet,
    rng: ChaCha8Rng,
    checks: u64,
    failures: Vec<Vector2<f64>>,
    pending: Option<Proposal>,
    search_half_width_m: f64,
    step_m: f64,
}

impl Pim {
    /// A PIM for `component` in `board` with `params` (its gross-defect prior included),
    /// seeded.
    pub fn new(
        component: &ComponentSpec,
        board: &BoardSpec,
        params: &PimParams,
        seed: u64,
    ) -> Result<Self, PimError> {
        params.validate("pim")?;
        let geometry = PinGeometry::new(component, board)?;
        let defects = DefectModel::new(component.defect_prior.clone(), geometry.pin_count());
        let perception = PerceptionModel::from_params(params);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let samples = SampleSet::draw(
            &geometry,
            &defects,
            &perception,
            params.n_smp as usize,
            &mut rng,
        );
        let sigma_m = params.sigma_x_m.max(params.sigma_y_m);
        let c = geometry.clearance_m();
        Ok(Self {
            params: *params,
            samples,
            rng,
            checks: 0,
            failures: Vec::new(),
            pending: None,
            // Beyond 5 sigma plus the largest bend and the clearance no draw can insert.
            search_half_width_m: 5.0 * sigma_m + component.defect_prior.max_bend_m + c,
            step_m: sigma_m.max(c),
        })
    }

    /// The parameters in use.
    pub fn params(&self) -> &PimParams {
        &self.params
    }

    /// Failed attempts reported so far (offsets, m).
    pub fn failures(&self) -> &[Vector2<f64>] {
        &self.failures
    }

    /// Draws still consistent with every failure.
    pub fn surviving_draws(&self) -> usize {
        self.samples.alive()
    }

    /// The board XY offsets (m) of the surviving draws: the belief about where the board is.
    pub fn belief_board_offsets_m(&self) -> Vec<[f64; 2]> {
        self.samples.board_offsets().map(|o| [o.x, o.y]).collect()
    }

    /// Posterior probability that the part has a gross defect (no offset inserts it), given
    /// the failures so far: `q / ((1 - q) Z + q)`, `Z` the fraction of draws surviving.
    pub fn gross_defect_probability(&self) -> f64 {
        let q = self.params.gross_defect_probability;
        let z = self.samples.alive() as f64 / self.samples.drawn().max(1) as f64;
        q / ((1.0 - q) * z + q)
    }

    /// P(an offset inserting `feasible` of the draws succeeds | failures so far).
    fn success_probability(&self, feasible: u32) -> f64 {
        let q = self.params.gross_defect_probability;
        let n = self.samples.drawn() as f64;
        let alive = self.samples.alive() as f64;
        (1.0 - q) * f64::from(feasible) / ((1.0 - q) * alive + q * n)
    }

    /// Fitness (lower is better) and inserting-draw count of offset `u`.
    fn evaluate(&mut self, u: Vector2<f64>) -> (f64, u32) {
        let score = self.samples.score(u, &mut self.checks);
        let alive = self.samples.alive().max(1) as f64;
        let value = f64::from(score.feasible) + DEPTH_WEIGHT * score.depth_sum / alive;
        (-value, score.feasible)
    }

    fn infer(&mut self) -> Proposal {
        let alive = self.samples.alive();
        if alive == 0 {
            return Proposal::Uninsertable {
                best_success_probability: 0.0,
            };
        }
        let mut best = (Vector2::zeros(), f64::INFINITY, 0u32);
        let starts = START_CANDIDATES.min(alive);
        for k in 0..=starts {
            let u = if k == 0 {
                Vector2::zeros()
            } else {
                self.samples.fit((k - 1) * alive / starts)
            };
            let (fitness, feasible) = self.evaluate(u);
            if fitness < best.1 {
                best = (u, fitness, feasible);
            }
        }
        let w = self.search_half_width_m;
        let options = CmaesOptions {
            population_size: Some(self.params.n_pop as usize),
            parent_number: Some(self.params.n_elite as usize),
            bounds: Some(Bounds::uniform(2, -w, w)),
            ..CmaesOptions::new(self.step_m, self.rng.next_u64())
        };
        // Options are valid by construction (validated params); without a search the best
        // start point is the answer.
        if let Ok(mut es) = Cmaes::new(best.0.as_slice(), options) {
            let mut fitness = Vec::with_capacity(self.params.n_pop as usize);
            for _ in 0..self.params.n_gen {
                let population: Vec<Vector2<f64>> =
                    es.ask().iter().map(|x| Vector2::new(x[0], x[1])).collect();
                fitness.clear();
                for u in population {
                    let (f, feasible) = self.evaluate(u);
                    fitness.push(f);
                    if f < best.1 {
                        best = (u, f, feasible);
                    }
                }
                if es.tell(&fitness).is_err() {
                    break;
                }
            }
        }
        let (offset_xy_m, _, feasible) = best;
        let success_probability = self.success_probability(feasible);
        if success_probability < self.params.min_success_probability || feasible == 0 {
            return Proposal::Uninsertable {
                best_success_probability: success_probability,
            };
        }
        Proposal::Attempt(Attempt {
            offset_xy_m,
            success_probability: Some(success_probability),
        })
    }
}

impl GoalProposer for Pim {
    /// Runs the inference; asking again before a failure is reported returns the same answer.
    fn propose(&mut self) -> Proposal {
        if let Some(p) = self.pending {
            return p;
        }
        let p = self.infer();
        self.pending = Some(p);
        p
    }

    fn report_failure(&mut self, offset_xy_m: Vector2<f64>) {
        self.samples.remove_feasible(offset_xy_m, &mut self.checks);
        self.failures.push(offset_xy_m);
        self.pending = None;
    }

    fn compute_checks(&self) -> u64 {
        self.checks
    }
}
