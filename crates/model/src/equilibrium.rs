//! Static equilibrium: the initial state of the reference run.

use nalgebra::{DMatrix, DVector};
use vehsim_forces::Road;

use crate::{GeneralizedForces, Model};

/// Settings of the equilibrium solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EquilibriumOptions {
    /// Converged when every generalized force is below this, N (N·m for
    /// angles), or below the rounding floor of the model's forces
    /// (`16 ε m g` with `m` the total mass) when that is larger.
    pub tolerance: f64,
    /// Newton iterations before giving up.
    pub max_iterations: usize,
}

impl Default for EquilibriumOptions {
    fn default() -> Self {
        Self { tolerance: 1e-10, max_iterations: 60 }
    }
}

/// A static equilibrium found by [`Model::static_equilibrium`].
#[derive(Debug, Clone, PartialEq)]
pub struct Equilibrium {
    /// The generalized positions, in the order of [`Model::coordinates`].
    pub q: Vec<f64>,
    /// The generalized forces left at `q` (all coordinates; the first, `x_B`,
    /// is held, not solved for).
    pub forces: Vec<f64>,
    /// The largest `|Q_k|` over the solved coordinates.
    pub residual: f64,
    /// Newton iterations used.
    pub iterations: usize,
    /// The vertical force of each tire, N.
    pub tire_forces: Vec<f64>,
}

/// Why no static equilibrium was found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EquilibriumError {
    /// Newton's method stopped above the tolerance.
    #[error(
        "static equilibrium not found: after {iterations} iterations the generalized force on {coordinate} is still {residual:.3e} (tolerance {tolerance:.0e})"
    )]
    NotConverged {
        /// Iterations used.
        iterations: usize,
        /// The largest remaining `|Q_k|`.
        residual: f64,
        /// The coordinate it is on.
        coordinate: String,
        /// The tolerance asked for.
        tolerance: f64,
    },
    /// The stiffness matrix is singular: some coordinate has no restoring
    /// force (e.g. a body with no spring and no tire under it).
    #[error(
        "static equilibrium not found: no restoring force on {coordinate} (the stiffness matrix is singular)"
    )]
    Singular {
        /// A coordinate without stiffness.
        coordinate: String,
    },
}

impl Model {
    /// The static equilibrium on the road with `x_B` held at `x_b` and every
    /// rate zero: `Q(q) = 0` for every coordinate but `x_B`, by a damped
    /// Newton method (finite-difference stiffness, step halving until the
    /// residual falls).
    ///
    /// The first guess sets each joint to its spring's free length, the
    /// chassis level and low enough for every tire to touch the road.
    ///
    /// # Errors
    /// When the residual does not fall below the tolerance, with the
    /// residual and the coordinate it is on; never a guess.
    pub fn static_equilibrium(
        &self,
        x_b: f64,
        options: &EquilibriumOptions,
    ) -> Result<Equilibrium, EquilibriumError> {
        let n = self.dof();
        let mut forces = GeneralizedForces::new(self);
        let zero = vec![0.0; n];
        let mut q = self.first_guess(x_b, &mut forces);
        let residual = |q: &[f64], out: &mut [f64], f: &mut GeneralizedForces| {
            f.evaluate(self, q, &zero, out);
            out[1..].iter().fold(0.0f64, |m, x| m.max(x.abs()))
        };
        let mut value = vec![0.0; n];
        let mut norm = residual(&q, &mut value, &mut forces);
        let mut iterations = 0;
        let (mut plus, mut minus, mut trial) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let m = n - 1; // unknowns: every coordinate but x_B
        // Forces of about the total weight are summed in each residual, so
        // rounding alone leaves about ε times that: a heavy model cannot
        // reach an absolute 1e-10 N.
        let floor = 16.0 * f64::EPSILON * self.total_mass() * self.gravity().acceleration;
        let tolerance = options.tolerance.max(floor);
        // Once converged, a few more Newton steps polish the residual down to
        // the rounding floor; stop as soon as one does not improve it.
        let mut polish = 0;
        while (norm > tolerance || polish < 4) && iterations < options.max_iterations {
            if norm <= tolerance {
                polish += 1;
            }
            iterations += 1;
            let mut stiffness = DMatrix::zeros(m, m);
            for c in 0..m {
                let h = 1e-7 * (1.0 + q[c + 1].abs());
                trial.copy_from_slice(&q);
                trial[c + 1] = q[c + 1] + h;
                residual(&trial, &mut plus, &mut forces);
                trial[c + 1] = q[c + 1] - h;
                residual(&trial, &mut minus, &mut forces);
                for r in 0..m {
                    stiffness[(r, c)] = (plus[r + 1] - minus[r + 1]) / (2.0 * h);
                }
            }
            let rhs = -DVector::from_column_slice(&value[1..]);
            let Some(step) = stiffness.lu().solve(&rhs) else {
                return Err(EquilibriumError::Singular { coordinate: self.worst(&value) });
            };
            // Halve the step until the residual falls (or accept the smallest).
            let mut alpha = 1.0;
            loop {
                trial.copy_from_slice(&q);
                for c in 0..m {
                    trial[c + 1] += alpha * step[c];
                }
                let t = residual(&trial, &mut plus, &mut forces);
                if t < norm || (alpha < 1e-6 && norm > tolerance) {
                    q.copy_from_slice(&trial);
                    value.copy_from_slice(&plus);
                    norm = t;
                    break;
                }
                if alpha < 1e-6 {
                    break;
                }
                alpha *= 0.5;
            }
            if polish > 0 && norm <= tolerance && alpha < 1e-6 {
                break; // polished as far as rounding allows
            }
        }
        if norm.is_nan() || norm > tolerance {
            return Err(EquilibriumError::NotConverged {
                iterations,
                residual: norm,
                coordinate: self.worst(&value),
                tolerance,
            });
        }
        forces.evaluate(self, &q, &zero, &mut value);
        Ok(Equilibrium {
            q,
            forces: value,
            residual: norm,
            iterations,
            tire_forces: forces.applied().tires.clone(),
        })
    }

    fn worst(&self, value: &[f64]) -> String {
        let k = (1..value.len())
            .max_by(|&a, &b| value[a].abs().total_cmp(&value[b].abs()))
            .unwrap_or(1);
        self.coordinates()[k].clone()
    }

    /// Joints at their springs' free lengths, chassis level, every tire
    /// 1 cm into the road.
    fn first_guess(&self, x_b: f64, forces: &mut GeneralizedForces) -> Vec<f64> {
        let tree = self.tree();
        let mut q = vec![0.0; self.dof()];
        q[0] = x_b;
        for s in self.springs() {
            q[tree.q_index(s.body)] = s.law.free_length;
        }
        let zero = vec![0.0; self.dof()];
        let mut scratch = vec![0.0; self.dof()];
        forces.evaluate(self, &q, &zero, &mut scratch);
        let state = forces.kinematics();
        let lowest = self
            .tires()
            .iter()
            .map(|t| {
                let c = self.tire_centre(t, state);
                t.law.radius + self.road().height(c.x) - c.y - 0.01
            })
            .fold(f64::INFINITY, f64::min);
        q[1] = if lowest.is_finite() { lowest } else { 0.0 };
        q
    }
}
