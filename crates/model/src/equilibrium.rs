//! Static equilibrium: the initial state of the reference run.

use nalgebra::{DMatrix, Vector3};
use vehsim_forces::Road;
use vehsim_kinematics::euler;

use crate::{GeneralizedForces, Model, Space};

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
    /// The generalized forces left at `q`, one per degree of freedom (in
    /// the order of [`Model::dof_names`]; the held coordinates' too).
    pub forces: Vec<f64>,
    /// The largest generalized force over the solved coordinates.
    pub residual: f64,
    /// The coordinates solved for, by name, each with the generalized
    /// force left on it (with loops, on the constraint manifold: `Rᵀ Q`;
    /// a spatial basebody's `z_B`, `roll_B`, `pitch_B` as the vertical
    /// force and the moments about the global X and Y axes).
    pub unknowns: Vec<(String, f64)>,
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
    /// The loops could not be charted or closed on the way (a loop that
    /// misses, a basebody the loops tie to the ground).
    #[error("static equilibrium not found: {0}")]
    Loop(#[source] crate::ModelError),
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

/// What the equilibrium holds, and how its unknowns make the positions.
///
/// Planar: `x_B` held, the unknowns are `y_B, θ_B` and the joints, and
/// their equations the generalized forces on them. Spatial: `x_B, y_B`
/// and the yaw held, the unknowns `z_B`, roll, pitch and the joints, and
/// their equations the vertical force, the moments about the global X and
/// Y axes (`W_B Q_ω`, the generalized forces of the body-axes `ω` turned
/// global) and the joints' forces. The forces are vertical, so the
/// horizontal forces and the moment about Z vanish whatever the unknowns.
/// A basebody fixed to the ground (a mechanism): held at the origin, the
/// unknowns the joints.
#[derive(Debug, Clone, Copy)]
enum Held {
    Planar { x: f64 },
    Spatial { x: f64, y: f64, yaw: f64 },
    Fixed { origin: &'static [f64], nv: usize },
}

impl Held {
    fn new(model: &Model, distance: f64) -> Self {
        if model.loops().closure().held_rows() > 0 {
            let basebody = model.tree().basebody();
            return Held::Fixed { origin: basebody.origin_coordinates(), nv: basebody.nv() };
        }
        match model.space() {
            Space::Planar => Held::Planar { x: distance },
            Space::Spatial => {
                let yaw = model.run().heading;
                Held::Spatial { x: distance * yaw.cos(), y: distance * yaw.sin(), yaw }
            }
        }
    }

    /// Degrees of freedom held.
    fn held(self) -> usize {
        match self {
            Held::Planar { .. } => 1,
            Held::Spatial { .. } => 3,
            Held::Fixed { nv, .. } => nv,
        }
    }

    /// The basebody's unknowns (its joints' come after them).
    fn basebody_unknowns(self) -> usize {
        match self {
            Held::Planar { .. } => 2,
            Held::Spatial { .. } => 3,
            Held::Fixed { .. } => 0,
        }
    }

    /// Tree velocities `w` of a unit change of the basebody's unknown `k`
    /// at positions `q` (the directions [`equations`](Self::equations)
    /// takes the forces on).
    fn direction(self, q: &[f64], k: usize, w: &mut [f64]) {
        w.fill(0.0);
        match self {
            Held::Planar { .. } => w[k + 1] = 1.0,
            Held::Spatial { .. } if k == 0 => w[2] = 1.0,
            Held::Spatial { .. } => {
                // A turn about the global X (k = 1) or Y axis, in body axes.
                let axis = euler::rotation(&q[3..7]).transpose().column(k - 1).into_owned();
                w[3..6].copy_from_slice(axis.as_slice());
            }
            Held::Fixed { .. } => unreachable!("a fixed basebody has no unknowns"),
        }
    }

    /// The positions of unknowns `u`.
    fn positions(self, u: &[f64], q: &mut [f64]) {
        match self {
            Held::Planar { x } => {
                q[0] = x;
                q[1..].copy_from_slice(u);
            }
            Held::Spatial { x, y, yaw } => {
                q[..3].copy_from_slice(&[x, y, u[0]]);
                q[3..7].copy_from_slice(&euler::from_roll_pitch_yaw(u[1], u[2], yaw));
                q[7..].copy_from_slice(&u[3..]);
            }
            Held::Fixed { origin, .. } => {
                q[..origin.len()].copy_from_slice(origin);
                q[origin.len()..].copy_from_slice(u);
            }
        }
    }

    /// The unknowns of positions `q`.
    fn unknowns(self, q: &[f64]) -> Vec<f64> {
        match self {
            Held::Planar { .. } => q[1..].to_vec(),
            Held::Spatial { .. } => {
                let [roll, pitch, _] = euler::roll_pitch_yaw(&q[3..7]);
                [q[2], roll, pitch].into_iter().chain(q[7..].iter().copied()).collect()
            }
            Held::Fixed { origin, .. } => q[origin.len()..].to_vec(),
        }
    }

    /// The equations: the generalized forces `forces` at positions `q` on
    /// the unknowns.
    fn equations(self, q: &[f64], forces: &[f64], out: &mut [f64]) {
        match self {
            Held::Planar { .. } => out.copy_from_slice(&forces[1..]),
            Held::Spatial { .. } => {
                let moment =
                    euler::rotation(&q[3..7]) * Vector3::new(forces[3], forces[4], forces[5]);
                out[..3].copy_from_slice(&[forces[2], moment.x, moment.y]);
                out[3..].copy_from_slice(&forces[6..]);
            }
            Held::Fixed { nv, .. } => out.copy_from_slice(&forces[nv..]),
        }
    }

    /// The name of unknown `k` in messages.
    fn name(self, model: &Model, k: usize) -> String {
        match self {
            Held::Planar { .. } => model.dof_names()[k + 1].clone(),
            Held::Spatial { .. } => match k {
                0 => "z_B".into(),
                1 => "roll_B".into(),
                2 => "pitch_B".into(),
                _ => model.dof_names()[k + 3].clone(),
            },
            Held::Fixed { nv, .. } => model.dof_names()[k + nv].clone(),
        }
    }
}

impl Model {
    /// The static equilibrium on the road with the basebody held at
    /// distance `x_b` along it and every rate zero: `Q(q) = 0` for every
    /// coordinate but the held ones, by a damped Newton method
    /// (finite-difference stiffness, step halving until the residual
    /// falls). A planar model holds `x_B = x_b`; a spatial one holds
    /// `x_B, y_B = x_b (cos ψ, sin ψ)` and the yaw `ψ` (the run's heading)
    /// and finds the height, roll, pitch and joints. A basebody fixed to
    /// the ground stays at the origin.
    ///
    /// With loops, the unknowns are the independent coordinates of the
    /// model's [`chart`](Model::chart) and the equations their generalized
    /// forces on the constraint manifold, `Rᵀ Q = 0` (virtual work; the
    /// dependent joints placed on `Φ = 0` at every evaluation), so the
    /// constraints' reactions are left in [`Equilibrium::forces`].
    ///
    /// The first guess is the model file's `[initial]` state when it gives
    /// one; otherwise each joint at its spring's free length, the chassis
    /// level and low enough for every tire to touch the road.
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
        let held = Held::new(self, x_b);
        let mut forces = GeneralizedForces::new(self);
        let zero = vec![0.0; n];
        let mut q = self.first_guess(held, &mut forces);
        let chart = self.chart(&q).map_err(EquilibriumError::Loop)?;
        chart.place(self, &mut q).map_err(EquilibriumError::Loop)?;
        // The tree's unknowns (as `held` reads them) and which are solved
        // for: the basebody's, then the chart's independent joints.
        let mut tree_unknowns = held.unknowns(&q);
        let nvb = self.tree().basebody().nv();
        let joint = |v: usize| held.basebody_unknowns() + v - nvb;
        let solved: Vec<usize> = (0..held.basebody_unknowns())
            .chain(chart.independent().iter().filter(|&&v| v >= nvb).map(|&v| joint(v)))
            .collect();
        let dependent: Vec<usize> = chart.dependent().iter().map(|&v| joint(v)).collect();
        let m = solved.len();
        let mut u: Vec<f64> = solved.iter().map(|&k| tree_unknowns[k]).collect();
        let mut generalized = vec![0.0; n];
        let mut all = vec![0.0; tree_unknowns.len()];
        let mut directions = DMatrix::zeros(n, m);
        // The equations at unknowns `u`, their largest magnitude (infinite
        // where the loops do not close).
        let mut residual =
            |u: &[f64], out: &mut [f64], q: &mut [f64], f: &mut GeneralizedForces| -> f64 {
                for (&k, &x) in solved.iter().zip(u) {
                    tree_unknowns[k] = x;
                }
                held.positions(&tree_unknowns, q);
                if !dependent.is_empty() {
                    if chart.place(self, q).is_err() {
                        out.fill(f64::INFINITY);
                        return f64::INFINITY;
                    }
                    // The next placement starts from this one.
                    tree_unknowns.copy_from_slice(&held.unknowns(q));
                }
                f.evaluate(self, q, &zero, &mut generalized);
                if dependent.is_empty() {
                    held.equations(q, &generalized, &mut all);
                    for (o, &k) in out.iter_mut().zip(&solved) {
                        *o = all[k];
                    }
                } else {
                    // Rᵀ Q: each unknown's direction completed on the manifold.
                    directions.fill(0.0);
                    let base = held.basebody_unknowns();
                    for (c, &k) in solved.iter().enumerate() {
                        let mut w = directions.column_mut(c);
                        if k < base {
                            held.direction(q, k, w.as_mut_slice());
                        } else {
                            w[k - base + nvb] = 1.0;
                        }
                    }
                    chart.complete_columns(self, q, &mut directions);
                    for (c, o) in out.iter_mut().enumerate() {
                        *o =
                            directions.column(c).iter().zip(&generalized).map(|(w, g)| w * g).sum();
                    }
                }
                out.iter().fold(0.0f64, |m, x| m.max(x.abs()))
            };
        let mut value = vec![0.0; m];
        let mut norm = residual(&u, &mut value, &mut q, &mut forces);
        let name = |k: usize| held.name(self, solved[k]);
        if !norm.is_finite() {
            return Err(EquilibriumError::NotConverged {
                iterations: 0,
                residual: norm,
                coordinate: name(self.worst(&value)),
                tolerance: options.tolerance,
            });
        }
        let mut iterations = 0;
        let (mut plus, mut minus, mut trial) = (vec![0.0; m], vec![0.0; m], vec![0.0; m]);
        let (mut stiffness, mut step) = (vec![0.0; m * m], vec![0.0; m]);
        let mut lu = vehsim_linalg::LuSolver::new(m);
        // Forces of about the total weight are summed in each residual, so
        // rounding alone leaves about ε times that: a heavy model cannot
        // reach an absolute 1e-10 N. A basebody's residual sums the
        // wrenches of all n bodies, whose rounding errors add as √n: the
        // floor grows with the model (with `Tᵀf` summed by one inward sweep,
        // a 200-wheel comb's residual rests at 21 ε W and a 1000-wheel
        // one's at 29 ε W, where 16 ε W stopped both).
        let bodies = self.bodies().len() as f64;
        let weight = self.total_mass() * self.gravity().acceleration;
        let floor = 16.0 * f64::EPSILON * weight * bodies.sqrt();
        let tolerance = options.tolerance.max(floor);
        // Once converged, a few more Newton steps polish the residual down to
        // the rounding floor; stop as soon as one does not improve it.
        let mut polish = 0;
        while (norm > tolerance || polish < 4) && iterations < options.max_iterations && m > 0 {
            if norm <= tolerance {
                polish += 1;
            }
            iterations += 1;
            // The stiffness by central differences, column-major.
            for (c, column) in stiffness.chunks_exact_mut(m).enumerate() {
                let h = 1e-7 * (1.0 + u[c].abs());
                trial.copy_from_slice(&u);
                trial[c] = u[c] + h;
                residual(&trial, &mut plus, &mut q, &mut forces);
                trial[c] = u[c] - h;
                residual(&trial, &mut minus, &mut q, &mut forces);
                for ((k, p), m) in column.iter_mut().zip(&plus).zip(&minus) {
                    *k = (p - m) / (2.0 * h);
                }
            }
            // The Newton step K Δu = -value (faer's blocked LU from
            // `vehsim_linalg::FAER_FROM` unknowns on: the factorization is
            // O(m³): a third of a 600-wheel comb's instructions with
            // nalgebra's unblocked one).
            for (s, v) in step.iter_mut().zip(&value) {
                *s = -v;
            }
            if lu.solve_in_place(&mut stiffness, &mut step).is_err() {
                return Err(EquilibriumError::Singular { coordinate: name(self.worst(&value)) });
            }
            // Halve the step until the residual falls (or accept the smallest).
            let mut alpha = 1.0;
            loop {
                trial.copy_from_slice(&u);
                for c in 0..m {
                    trial[c] += alpha * step[c];
                }
                let t = residual(&trial, &mut plus, &mut q, &mut forces);
                if t < norm || (alpha < 1e-6 && norm > tolerance && t.is_finite()) {
                    u.copy_from_slice(&trial);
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
                coordinate: name(self.worst(&value)),
                tolerance,
            });
        }
        residual(&u, &mut value, &mut q, &mut forces);
        forces.evaluate(self, &q, &zero, &mut generalized);
        Ok(Equilibrium {
            q,
            forces: generalized,
            residual: norm,
            unknowns: value.iter().enumerate().map(|(k, &f)| (name(k), f)).collect(),
            iterations,
            tire_forces: forces.applied().tires.clone(),
        })
    }

    /// The unknown of the largest `|value|`.
    fn worst(&self, value: &[f64]) -> usize {
        (0..value.len()).max_by(|&a, &b| value[a].abs().total_cmp(&value[b].abs())).unwrap_or(0)
    }

    /// Joints at their springs' free lengths, chassis level, every tire
    /// 1 cm into the road.
    fn first_guess(&self, held: Held, forces: &mut GeneralizedForces) -> Vec<f64> {
        if let Some(initial) = self.loops().initial() {
            return initial.q.clone();
        }
        let tree = self.tree();
        let mut q = vec![0.0; self.nq()];
        let level = vec![0.0; self.dof() - held.held()];
        held.positions(&level, &mut q);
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
                let ([s, height], _) = self.on_road(&c, &Vector3::zeros());
                t.law.radius + self.ground().track(t.track).height(s) - height - 0.01
            })
            .fold(f64::INFINITY, f64::min);
        let vertical = match held {
            Held::Planar { .. } => 1,
            Held::Spatial { .. } => 2,
            Held::Fixed { .. } => return q,
        };
        q[vertical] = if lowest.is_finite() { lowest } else { 0.0 };
        q
    }
}
