//! A chassis carrying suspension superelements: which models the
//! catalogue covers, and the formulation over its planar and spatial
//! engines.

use std::sync::Arc;

use vehsim_integrate::SecondOrder;
use vehsim_kinematics::{Basebody, JointKind};
use vehsim_model::{AppliedForces, DynamicsError, Formulation, Model, relative};
use vehsim_topology::escape;

use crate::catalogue::SuperelementKind;
use crate::engine;
use crate::planar::PlanarAlgebra;
use crate::spatial::SpatialAlgebra;

/// Why a model is not a chassis carrying superelements of the catalogue.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SuperelementError {
    /// A body that is not one body on one joint at the chassis.
    #[error(
        "the superelement method does not cover body '{}': {reason}; its catalogue \
         (translational strut, trailing arm) has one body on one joint at the basebody",
        escape(.body)
    )]
    NotCovered {
        /// The body.
        body: String,
        /// What about it is outside the catalogue.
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
/// chassis carrying superelements of the catalogue, one per non-chassis
/// body, each in closed form and assembled as many times as the model
/// repeats it. State `[q, q̇]`: `q = (x_B, y_B, θ_B, s_1, ...)` for a planar
/// chassis, `(r_B, e, s_1, ...)` for a spatial one.
#[derive(Debug, Clone)]
pub struct Superelement {
    model: Arc<Model>,
    kinds: Vec<SuperelementKind>,
    engine: Engine,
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
        let kinds = catalogue(&model)?;
        let tree = model.tree();
        let engine = match tree.basebody() {
            Basebody::Planar if tree.is_planar() => {
                Engine::Planar(Box::new(engine::Engine::new(Arc::clone(&model), &kinds)))
            }
            Basebody::Planar => return Err(SuperelementError::NotPlanar),
            Basebody::Spatial => {
                Engine::Spatial(Box::new(engine::Engine::new(Arc::clone(&model), &kinds)))
            }
        };
        Ok(Self { model, kinds, engine })
    }

    /// The superelement types, one per non-chassis body in body order.
    pub fn kinds(&self) -> Vec<SuperelementKind> {
        self.kinds.clone()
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

/// The catalogue types of a model's bodies (body `e + 1` for entry `e`), in
/// the chassis frame; the first body that is not one body on one joint at
/// the chassis is refused, with the reason.
fn catalogue(model: &Model) -> Result<Vec<SuperelementKind>, SuperelementError> {
    let tree = model.tree();
    let topology = tree.topology();
    let frames = tree.reference_frames();
    let mut kinds = Vec::with_capacity(tree.len() - 1);
    for (i, frame) in frames.iter().enumerate().skip(1) {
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
        kinds.push(match tree.joint(i).kind {
            JointKind::Translational => {
                SuperelementKind::TranslationalStrut { attachment: origin, axis }
            }
            JointKind::Revolute => SuperelementKind::TrailingArm { pivot: origin, axis },
        });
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
        _t: f64,
        q: &[f64],
        v: &[f64],
        a: &mut [f64],
    ) -> Result<(), DynamicsError> {
        self.forward_dynamics(q, v, a)?;
        relative::finite_accelerations(a)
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
}
