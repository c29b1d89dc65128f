//! The one place that turns a method into a formulation: a typed factory
//! per method ([`Build`]), handed to work that needs one ([`BuildJob`])
//! by [`with_builder`], monomorphized for each formulation.
//!
//! A run needs one formulation of one model ([`crate::with_method`] builds
//! it through here); a frequency response needs the same method's
//! formulation of several models (the linear model on a raised and a
//! sloped road under each tire), so it takes the factory.

use std::sync::Arc;

use vehsim_cartesian::{Cartesian, CartesianOptions};
use vehsim_model::{Formulation, Model, Stabilization};
use vehsim_recursive::Recursive;
use vehsim_superelement::Superelement;
use vehsim_velocity_transform::{Solver as VtSolver, VelocityTransform};

use crate::{Method, RunOptions};

/// A method that cannot take a model (the superelement catalogue does not
/// cover a body; a Cartesian option the model cannot meet).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{method} cannot run this model: {reason}")]
pub struct Unsupported {
    /// The method's name.
    pub method: &'static str,
    /// Why.
    pub reason: String,
}

/// Builds one method's formulation of any model.
pub trait Build {
    /// The formulation it builds.
    type Formulation: Formulation;
    /// `model`'s formulation.
    ///
    /// # Errors
    /// [`Unsupported`] when the method cannot take the model.
    fn build(&self, model: Arc<Model>) -> Result<Self::Formulation, Unsupported>;
}

/// Work done with one method's factory, whichever it is.
pub trait BuildJob {
    /// What the work gives.
    type Output;
    /// Does the work with `build`.
    fn run<B: Build>(self, build: B) -> Self::Output;
}

/// The Cartesian formulation's factory, with its options.
#[derive(Debug, Clone, Copy)]
pub struct BuildCartesian(pub CartesianOptions);

/// The velocity transformation's factory, with its solver.
#[derive(Debug, Clone, Copy)]
pub struct BuildVelocityTransform(pub VtSolver, pub Stabilization);

/// The superelement formulation's factory.
#[derive(Debug, Clone, Copy)]
pub struct BuildSuperelement;

/// The recursive formula's factory.
#[derive(Debug, Clone, Copy)]
pub struct BuildRecursive(pub Stabilization);

impl Build for BuildCartesian {
    type Formulation = Cartesian;
    fn build(&self, model: Arc<Model>) -> Result<Cartesian, Unsupported> {
        Cartesian::new(model, self.0).map_err(|e| unsupported(Method::Cartesian, e))
    }
}

impl Build for BuildVelocityTransform {
    type Formulation = VelocityTransform;
    fn build(&self, model: Arc<Model>) -> Result<VelocityTransform, Unsupported> {
        Ok(VelocityTransform::with_solver(model, self.0).with_stabilization(self.1))
    }
}

impl Build for BuildSuperelement {
    type Formulation = Superelement;
    fn build(&self, model: Arc<Model>) -> Result<Superelement, Unsupported> {
        Superelement::new(model).map_err(|e| unsupported(Method::Superelement, e))
    }
}

impl Build for BuildRecursive {
    type Formulation = Recursive;
    fn build(&self, model: Arc<Model>) -> Result<Recursive, Unsupported> {
        Ok(Recursive::new(model).with_stabilization(self.0))
    }
}

fn unsupported(method: Method, reason: impl ToString) -> Unsupported {
    Unsupported { method: method.name(), reason: reason.to_string() }
}

/// `method`'s factory (the Cartesian and velocity transformation ones with
/// `options`' solver, and those of the methods that carry dependent
/// coordinates with its stabilization), handed to `job`.
pub fn with_builder<J: BuildJob>(method: Method, options: &RunOptions, job: J) -> J::Output {
    match method {
        Method::Cartesian => job.run(BuildCartesian(options.cartesian())),
        Method::VelocityTransform => job.run(BuildVelocityTransform(
            options.velocity_transform_solver(),
            options.formulation.stabilization,
        )),
        Method::Superelement => job.run(BuildSuperelement),
        Method::Recursive => job.run(BuildRecursive(options.formulation.stabilization)),
    }
}
