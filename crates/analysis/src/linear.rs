//! The equations of motion linearized about a state.

use nalgebra::DMatrix;
use vehsim_model::{DynamicsError, Formulation, Model};

/// Why a linear analysis failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    /// The formulation could not be evaluated at a perturbed state.
    #[error("{method} cannot be evaluated near the equilibrium: {source}")]
    Dynamics {
        /// The method.
        method: &'static str,
        /// Why.
        source: DynamicsError,
    },
    /// The eigenvalue solver did not converge.
    #[error("the eigenvalues of the linear model were not found ({0})")]
    Eigen(String),
    /// The frequency response needs a forward speed.
    #[error(
        "the frequency response needs a forward speed above zero (the wheelbase delay), got {0} m/s"
    )]
    Speed(f64),
    /// A model without tires has no road input.
    #[error("the model has no tire: there is no road input to respond to")]
    NoTire,
    /// A run stopped (a ride's), or its initial state was not found.
    #[error(transparent)]
    Simulation(#[from] vehsim_driver::SimulationError),
    /// The method cannot take the model.
    #[error(transparent)]
    Unsupported(#[from] vehsim_driver::Unsupported),
    /// Several formulations' modes do not correspond one to one (their
    /// numbers differ, or which are rigid).
    #[error("the formulations' modes do not correspond: {0}")]
    Correspondence(String),
    /// The static equilibrium was not found.
    #[error(transparent)]
    Equilibrium(#[from] vehsim_model::EquilibriumError),
    /// A signal's metrics could not be formed (a window too short ...).
    #[error(transparent)]
    Signal(#[from] vehsim_signal::SignalError),
    /// A ride would leave its tabulated road.
    #[error("{0}")]
    OffTheRoad(String),
    /// The model's loops have no chart at the state (a loop closed to the
    /// ground under a moving basebody), or do not close there.
    #[error(transparent)]
    Model(#[from] vehsim_model::ModelError),
    /// A mechanism its constraints lock: no coordinate to linearize in.
    #[error("the model is locked by its constraints (0 degrees of freedom): it has no modes")]
    Locked,
    /// A frequency response of a model whose basebody is held (a rig): the
    /// response is the chassis' motion.
    #[error(
        "the frequency response is of the chassis' motion, and this model's basebody is held to \
         the ground (a rig)"
    )]
    Held,
}

/// Which coefficient stands for an asymmetric damper in the linear model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Damping {
    /// The mean of rebound and compression (the central difference across
    /// zero rate).
    #[default]
    Mean,
    /// The rebound coefficient.
    Rebound,
    /// The compression coefficient.
    Compression,
    /// No damping, the tires' included (the undamped modes).
    None,
}

impl Damping {
    /// The coefficient of a damper in rebound `rebound`, compression
    /// `compression`.
    pub fn coefficient(self, rebound: f64, compression: f64) -> f64 {
        match self {
            Self::Mean => 0.5 * (rebound + compression),
            Self::Rebound => rebound,
            Self::Compression => compression,
            Self::None => 0.0,
        }
    }
}

/// The model the linear analysis sees: on flat ground (the road is an
/// input, not part of the vehicle), every damper of one coefficient, tire
/// damping removed with [`Damping::None`].
pub fn linear_model(model: &Model, damping: Damping) -> Model {
    let m =
        model.on_flat_road().with_linear_dampers(|d| damping.coefficient(d.rebound, d.compression));
    match damping {
        Damping::None => m.with_tire_damping(|_| 0.0),
        _ => m,
    }
}

/// The central-difference step of [`linearize`], in the tangent
/// coordinates (m, rad, m/s, rad/s): the truncation error is `h² f'''/6`,
/// about 1e-12 of a vehicle's stiffness terms, and the rounding error
/// `ε |f| / h`, about 1e-10 of them (the test of the quarter car shows the
/// eigenvalues exact to 1e-9 relative).
pub const STEP: f64 = 1e-6;

/// `ẋ = A x` about `(q0, v0)`: `x = (δz, δż)` in tangent coordinates of
/// the model's independent coordinates `z` (one per degree of freedom:
/// every tree coordinate for a tree, the [`Chart`](vehsim_model::Chart)'s with loops),
/// `A = [0, 1; ∂z̈/∂z, ∂z̈/∂ż]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Linearization {
    /// `A`, `2n × 2n`.
    pub a: DMatrix<f64>,
    /// The positions linearized about.
    pub q: Vec<f64>,
    /// The velocities linearized about.
    pub v: Vec<f64>,
    /// The method.
    pub method: &'static str,
    /// The tree velocities (as [`Model::dof_names`]) the rows and columns
    /// of `A` are written in: every one for a tree, the independent ones of
    /// a model with loops.
    pub coordinates: Vec<usize>,
    /// `R` at `q` (`n_v × n`): the tree velocities of a unit rate of each
    /// coordinate (the identity for a tree).
    pub tangent: DMatrix<f64>,
}

impl Linearization {
    /// The number of degrees of freedom.
    pub fn dof(&self) -> usize {
        self.coordinates.len()
    }

    /// `∂q̈/∂q`.
    pub fn stiffness(&self) -> DMatrix<f64> {
        let n = self.dof();
        self.a.view((n, 0), (n, n)).into_owned()
    }
}

/// The generalized accelerations of `f` at `(q, v)`, evaluated through the
/// formulation's own state (a Cartesian formulation's consistent state).
///
/// # Errors
/// When the formulation cannot be evaluated there.
pub fn accelerations<F: Formulation>(
    f: &mut F,
    q: &[f64],
    v: &[f64],
) -> Result<Vec<f64>, DynamicsError> {
    let mut x = vec![0.0; f.dimension()];
    f.initial_state(q, v, &mut x)?;
    let mut dx = vec![0.0; x.len()];
    f.derivative(0.0, &x, &mut dx)?;
    let mut a = vec![0.0; f.model().dof()];
    f.generalized_acceleration(&x, &dx, &mut a);
    Ok(a)
}

/// The formulation's equations of motion linearized about `(q0, v0)` by
/// central differences of step `step` ([`STEP`]) in tangent coordinates:
/// positions perturbed by `q ⊕ h e_k` (the configuration advanced by a
/// unit velocity for `h`: a small rotation in the basebody's own axes for a
/// spatial one), velocities by `h e_k`. The kinematic rows are `δq̇ = δv`,
/// exactly at a state without rotation.
///
/// With loops, `k` runs over the independent coordinates of the model's
/// [`Chart`](vehsim_model::Chart) at `q0`: each perturbed state is placed back on the
/// constraint manifold (the dependent positions by Newton's method on `Φ`,
/// the dependent rates from `Φ_q v = 0`), so `A` is the linearization on
/// the manifold, in the independent coordinates.
///
/// # Errors
/// [`AnalysisError::Dynamics`] when an evaluation fails;
/// [`AnalysisError::Model`] when the loops have no chart at `q0` or do
/// not close at a perturbed state.
pub fn linearize<F: Formulation>(
    f: &mut F,
    q0: &[f64],
    v0: &[f64],
    step: f64,
) -> Result<Linearization, AnalysisError> {
    let method = f.name();
    let fail = |source| AnalysisError::Dynamics { method, source };
    let model = f.model().clone();
    let tree = model.tree();
    let chart = model.chart(q0)?;
    if chart.dof() == 0 {
        return Err(AnalysisError::Locked);
    }
    let coordinates = chart.independent().to_vec();
    let n = coordinates.len();
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    for k in 0..n {
        a[(k, n + k)] = 1.0;
    }
    let mut q = vec![0.0; q0.len()];
    let mut direction = vec![0.0; tree.nv()];
    for k in 0..2 * n {
        let mut column = |sign: f64| -> Result<Vec<f64>, AnalysisError> {
            direction.fill(0.0);
            let mut v = v0.to_vec();
            if k < n {
                direction[coordinates[k]] = 1.0;
                tree.integrate_configuration(q0, &direction, sign * step, &mut q);
                chart.place(&model, &mut q)?;
            } else {
                q.copy_from_slice(q0);
                v[coordinates[k - n]] += sign * step;
            }
            chart.complete(&model, &q, &mut v);
            accelerations(f, &q, &v).map_err(fail)
        };
        let plus = column(1.0)?;
        let minus = column(-1.0)?;
        for (r, &c) in coordinates.iter().enumerate() {
            a[(n + r, k)] = (plus[c] - minus[c]) / (2.0 * step);
        }
    }
    let tangent = chart.tangent(&model, q0);
    Ok(Linearization { a, q: q0.to_vec(), v: v0.to_vec(), method, coordinates, tangent })
}
