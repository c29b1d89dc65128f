//! A chassis carrying suspension superelements: which models the
//! catalogue covers, and the formulation over its planar and spatial
//! engines.

use std::sync::Arc;

use vehsim_integrate::SecondOrder;
use vehsim_kinematics::{Basebody, JointKind};
use vehsim_model::{AppliedForces, DynamicsError, Formulation, LoopDynamics, Model, relative};
use vehsim_topology::escape;

use crate::catalogue::SuperelementKind;
use crate::engine;
use crate::kinematic::{self, Subsystem};
use crate::planar::PlanarAlgebra;
use crate::spatial::SpatialAlgebra;

/// Why a model is not a chassis carrying superelements of the catalogue.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SuperelementError {
    /// A body that is not one body on one joint at the chassis, nor in a
    /// subsystem whose loops close inside it with one degree of freedom.
    #[error(
        "the superelement method does not cover body '{}': {reason}; its catalogue \
         (translational strut, trailing arm) has one body on one joint at the basebody, \
         its kinematic superelements a subsystem closed by its own loops with one degree \
         of freedom",
        escape(.body)
    )]
    NotCovered {
        /// The body.
        body: String,
        /// What about it is outside the catalogue.
        reason: String,
    },
    /// A cut constraint that closes no loop inside a subsystem hanging
    /// from the basebody.
    #[error("the superelement method does not cover constraint '{constraint}': {reason}")]
    Constraint {
        /// The constraint's name.
        constraint: String,
        /// Why.
        reason: String,
    },
    /// A planar basebody carrying joints that leave the X-Y plane (only
    /// `Model::from_tree` builds such models).
    #[error(
        "the superelement method needs a planar model or a spatial basebody \
         (a planar basebody carrying 3-D joints is not covered)"
    )]
    NotPlanar,
}

/// The suspension superelement formulation (the paper's section 2.2): a
/// chassis carrying superelements of the catalogue, each in closed form and
/// assembled as many times as the model repeats it, and kinematic
/// superelements: subsystems whose loops close inside them, in one
/// independent coordinate each. State `[q, q̇]` in the tree's coordinates:
/// `q = (x_B, y_B, θ_B, s_1, ...)` for a planar chassis, `(r_B, e, s_1,
/// ...)` for a spatial one; a kinematic superelement's dependent
/// coordinates ride along, solved from its independent one at every
/// evaluation and at the end of every step (its dynamics is the
/// independent coordinate's alone).
#[derive(Debug, Clone)]
pub struct Superelement {
    model: Arc<Model>,
    kinds: Vec<SuperelementKind>,
    engine: Engine,
    /// The constraint violation's diagnostics of a model with loops.
    loops: Option<Box<LoopDynamics>>,
}

/// The one engine ([`engine::Engine`]), monomorphized for each algebra.
#[derive(Debug, Clone)]
enum Engine {
    Planar(Box<engine::Engine<PlanarAlgebra, 3>>),
    Spatial(Box<engine::Engine<SpatialAlgebra, 6>>),
}

impl Superelement {
    /// The formulation of a chassis carrying superelements.
    ///
    /// # Errors
    /// A body that is not a single body on one joint at the chassis (names
    /// it), or a planar basebody carrying joints out of its plane.
    pub fn new(model: impl Into<Arc<Model>>) -> Result<Self, SuperelementError> {
        let model = model.into();
        let (kinematic, covered) = kinematic::cover(&model)?;
        let catalogue = catalogue(&model, &covered)?;
        let tree = model.tree();
        let engine =
            match tree.basebody() {
                Basebody::Planar if tree.is_planar() => Engine::Planar(Box::new(
                    engine::Engine::new(Arc::clone(&model), &catalogue, kinematic),
                )),
                Basebody::Planar => return Err(SuperelementError::NotPlanar),
                Basebody::Spatial => Engine::Spatial(Box::new(engine::Engine::new(
                    Arc::clone(&model),
                    &catalogue,
                    kinematic,
                ))),
            };
        let loops = (!model.loops().is_empty()).then(|| Box::new(LoopDynamics::new(&model)));
        let kinds = catalogue.into_iter().map(|(kind, _)| kind).collect();
        Ok(Self { model, kinds, engine, loops })
    }

    /// The catalogue superelements' types, in body order (one per body
    /// outside the kinematic superelements).
    pub fn kinds(&self) -> Vec<SuperelementKind> {
        self.kinds.clone()
    }

    /// The kinematic superelements: each subsystem closed by its own loops,
    /// its bodies and its independent coordinate.
    pub fn subsystems(&self) -> Vec<Subsystem> {
        match &self.engine {
            Engine::Planar(e) => e.subsystems(),
            Engine::Spatial(e) => e.subsystems(),
        }
    }

    /// Forward dynamics: `q̈` at `(q, q̇)` from the closed-form equations.
    ///
    /// # Errors
    /// When the chassis' condensed system or a superelement's mass is not
    /// positive definite.
    pub fn forward_dynamics(
        &mut self,
        q: &[f64],
        v: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), DynamicsError> {
        match &mut self.engine {
            Engine::Planar(e) => e.forward_dynamics(q, v, qdd),
            Engine::Spatial(e) => e.forward_dynamics(q, v, qdd),
        }
    }
}

/// The catalogue types of a model's bodies not `covered` by a kinematic
/// superelement, each with its body, in the chassis frame; the first body
/// that is not one body on one joint at the chassis is refused, with the
/// reason.
fn catalogue(
    model: &Model,
    covered: &[bool],
) -> Result<Vec<(SuperelementKind, usize)>, SuperelementError> {
    let tree = model.tree();
    let topology = tree.topology();
    let frames = tree.reference_frames();
    let mut kinds = Vec::with_capacity(tree.len() - 1);
    for (i, frame) in frames.iter().enumerate().skip(1).filter(|(i, _)| !covered[*i]) {
        let body = topology.body_name(i).to_owned();
        let parent = topology.parent(i).expect("non-basebody body");
        if parent != 0 {
            return Err(SuperelementError::NotCovered {
                body,
                reason: format!(
                    "it hangs from '{}', not from the basebody '{}'",
                    escape(topology.body_name(parent)),
                    escape(topology.body_name(0))
                ),
            });
        }
        if let Some(&child) = topology.children(i).first() {
            return Err(SuperelementError::NotCovered {
                body,
                reason: format!(
                    "it carries body '{}' (a chain of more than one link)",
                    escape(topology.body_name(child))
                ),
            });
        }
        let (origin, axis) = (frame.origin, frame.z_axis());
        let kind = match tree.joint(i).kind {
            JointKind::Translational => {
                SuperelementKind::TranslationalStrut { attachment: origin, axis }
            }
            JointKind::Revolute => SuperelementKind::TrailingArm { pivot: origin, axis },
        };
        kinds.push((kind, i));
    }
    Ok(kinds)
}

impl SecondOrder for Superelement {
    type Error = DynamicsError;
    type Configuration = Model;

    fn configuration(&self) -> &Model {
        &self.model
    }

    #[inline]
    fn acceleration(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        a: &mut [f64],
    ) -> Result<(), DynamicsError> {
        match &mut self.engine {
            Engine::Planar(e) => e.set_time(t),
            Engine::Spatial(e) => e.set_time(t),
        }
        self.forward_dynamics(q, v, a)?;
        relative::finite_accelerations(a)
    }

    /// The Euler parameters normalized and every kinematic superelement's
    /// dependent coordinates solved from its independent one.
    fn end_step(&mut self, q: &mut [f64], v: &mut [f64]) -> Result<(), DynamicsError> {
        self.model.tree().basebody().normalize(q);
        match &mut self.engine {
            Engine::Planar(e) => e.project(q, v),
            Engine::Spatial(e) => e.project(q, v),
        }
    }
}

impl Formulation for Superelement {
    fn name(&self) -> &'static str {
        "superelement"
    }

    fn model(&self) -> &Model {
        &self.model
    }

    fn forces(&self) -> &AppliedForces {
        match &self.engine {
            Engine::Planar(e) => e.forces(),
            Engine::Spatial(e) => e.forces(),
        }
    }

    /// The relative-coordinate state `[q, q̇]`; a kinematic superelement's
    /// warm start forgets the last run.
    fn initial_state(
        &mut self,
        q: &[f64],
        v: &[f64],
        state: &mut [f64],
    ) -> Result<(), DynamicsError> {
        match &mut self.engine {
            Engine::Planar(e) => e.restart(),
            Engine::Spatial(e) => e.restart(),
        }
        relative::initial_state(&self.model, q, v, state);
        Ok(())
    }

    fn diagnostic_names(&self) -> &[&'static str] {
        relative::loop_diagnostic_names(self.loops.as_deref())
    }

    fn diagnostics(&mut self, state: &[f64], out: &mut [f64]) {
        relative::loop_diagnostics(&self.model, self.loops.as_deref_mut(), state, out);
    }
}
