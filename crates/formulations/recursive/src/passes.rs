//! The articulated-body passes of the forward dynamics
//! (`docs/recursive.md`, sections 3 and 5), generic over the [`Algebra`].

use vehsim_model::DynamicsError;

use crate::algebra::Algebra;

/// What the passes read of each joint, straight from the formulation's
/// kinematic state (no copy into the links).
pub(crate) trait Joints<A: Algebra> {
    /// Joint `i`'s terms, read in one go (one lookup per link and pass).
    fn joint(&self, i: usize) -> JointTerms<A>;
}

/// The terms of one joint the passes use.
pub(crate) struct JointTerms<A: Algebra> {
    /// `S_i`: the joint's motion per unit rate.
    pub(crate) motion: A::Motion,
    /// `c_i`: the joint's velocity-product acceleration (no angular part in
    /// the plane: [`Algebra::apply_product`] relies on it).
    pub(crate) velocity_product: A::Vector,
    /// `r_{p,i}`: from the parent's origin to the body's.
    pub(crate) offset: A::Offset,
}

/// One body's terms, kept together.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Link<A: Algebra> {
    /// The parent's index (0 for the basebody itself).
    pub(crate) parent: usize,
    /// In: the rigid inertia about the origin; out: the articulated inertia
    /// `I^A` of the body and its subtree (the joint's `I^A - U Uᵀ/D` is not
    /// kept).
    pub(crate) inertia: A::Inertia,
    /// In: velocity-product force minus the applied one; out: `p^A`.
    pub(crate) bias: A::Vector,
    /// The body's acceleration (the basebody's set between the passes).
    pub(crate) acceleration: A::Vector,
    u: A::Vector,
    d_inv: f64,
    effort: f64,
}

/// The links of a tree, parents first, and the two passes over them.
#[derive(Debug, Clone)]
pub(crate) struct Passes<A: Algebra> {
    pub(crate) links: Vec<Link<A>>,
    /// The links the passes visit (all but the basebody and the condensed
    /// ones), parents first.
    general: Vec<usize>,
}

impl<A: Algebra> Passes<A> {
    pub(crate) fn new(parents: &[usize], zero_inertia: A::Inertia) -> Self {
        let links = parents
            .iter()
            .map(|&parent| Link {
                parent,
                inertia: zero_inertia,
                bias: A::zero(),
                acceleration: A::zero(),
                u: A::zero(),
                d_inv: 0.0,
                effort: 0.0,
            })
            .collect();
        Self { general: (1..parents.len()).collect(), links }
    }

    /// Marks link `i` as condensed: the engine passes its articulated
    /// inertia and bias force to its parent before [`inward`](Self::inward)
    /// and finds its acceleration after [`outward`](Self::outward); the two
    /// passes skip it.
    pub(crate) fn condense(&mut self, i: usize) {
        self.general.retain(|&k| k != i);
    }

    /// Whether no link is condensed: the passes then walk the plain range
    /// of links, whose bounds the compiler sees (walking the list of
    /// indices costs some 11 instructions per link and pass in bounds
    /// checks: 29 811 against 28 423 instructions per evaluation of the
    /// 64-link tree of `profile_eval tree-64`).
    fn all_general(&self) -> bool {
        self.general.len() + 1 == self.links.len()
    }

    /// Inward, leaves first, over the links that are not condensed:
    /// `U = I^A S`, `D = Sᵀ U`, `u = τ - Sᵀ p^A`; the parent gets
    /// `Xᵀ (I^A - U Uᵀ/D) X` and `Xᵀ (p^A + I^a c + U u/D)`.
    /// `tau[i - 1]` is `τ_i`, the generalized force of the springs and
    /// dampers on joint `i`.
    pub(crate) fn inward(
        &mut self,
        joints: &impl Joints<A>,
        tau: &[f64],
    ) -> Result<(), DynamicsError> {
        let tau = &tau[..self.links.len() - 1];
        if self.all_general() {
            for i in (1..self.links.len()).rev() {
                self.articulate(i, joints, tau)?;
            }
        } else {
            for k in (0..self.general.len()).rev() {
                self.articulate(self.general[k], joints, tau)?;
            }
        }
        Ok(())
    }

    /// Link `i`'s step of [`inward`](Self::inward).
    #[inline(always)]
    fn articulate(
        &mut self,
        i: usize,
        joints: &impl Joints<A>,
        tau: &[f64],
    ) -> Result<(), DynamicsError> {
        let tau = tau[i - 1];
        let (head, tail) = self.links.split_at_mut(i);
        let link = &mut tail[0];
        let JointTerms { motion: s, velocity_product: c, offset: r } = joints.joint(i);
        let u = A::apply_motion(&link.inertia, &s);
        let d = A::power(&s, &u);
        if d.is_nan() || d <= 0.0 {
            std::hint::cold_path();
            return Err(DynamicsError::Singular { matrix: "articulated inertia of a joint" });
        }
        let d_inv = 1.0 / d;
        let effort = tau - A::power(&s, &link.bias);
        // I^a = I^A - U Uᵀ / D, then p^a = p^A + I^a c + U u / D, in
        // registers: written back and read again, they would wait on the
        // stores.
        let mut inertia = link.inertia;
        A::remove(&mut inertia, &u, d_inv);
        let mut passed = link.bias;
        passed += A::apply_product(&inertia, &c);
        passed += u * (effort * d_inv);
        (link.u, link.d_inv, link.effort) = (u, d_inv, effort);
        let parent = &mut head[link.parent];
        parent.bias += A::force_to_parent(&passed, &r);
        A::add_shifted(&mut parent.inertia, &inertia, &r);
        Ok(())
    }

    /// The inward pass of `M⁻¹ τ`, after an [`inward`](Self::inward) at the
    /// same positions: the articulated inertias, `U` and `D` kept, only the
    /// forces passed. Each link's bias holds the force applied on it
    /// (negated, as `p`) on entry and `p^A` on exit, with no
    /// velocity-product term: `u = τ - Sᵀ p^A`, the parent gets
    /// `Xᵀ (p^A + U u/D)`. With [`outward`](Self::outward) over joints
    /// without velocity products ([`Quiet`]), the accelerations are
    /// `M⁻¹ τ` (Featherstone, *RBDA*, §8: the loop closures' extra
    /// solves, O(n) each).
    pub(crate) fn inward_forces(&mut self, joints: &impl Joints<A>, tau: &[f64]) {
        let tau = &tau[..self.links.len() - 1];
        let pass = |links: &mut [Link<A>], i: usize| {
            let (head, tail) = links.split_at_mut(i);
            let link = &mut tail[0];
            let JointTerms { motion: s, offset: r, .. } = joints.joint(i);
            let effort = tau[i - 1] - A::power(&s, &link.bias);
            let mut passed = link.bias;
            passed += link.u * (effort * link.d_inv);
            link.effort = effort;
            head[link.parent].bias += A::force_to_parent(&passed, &r);
        };
        if self.all_general() {
            for i in (1..self.links.len()).rev() {
                pass(&mut self.links, i);
            }
        } else {
            for k in (0..self.general.len()).rev() {
                pass(&mut self.links, self.general[k]);
            }
        }
    }

    /// Outward from the basebody's acceleration (`links[0].acceleration`),
    /// over the links that are not condensed:
    /// `a_i = X a_p + c_i`, `q̈_i = (u_i - U_iᵀ a_i)/D_i`, `a_i += S_i q̈_i`;
    /// `q̈_i` goes to `qdd[i - 1]`.
    ///
    /// Returns `Σ q̈_i · 0`: zero when every `q̈_i` is finite, NaN otherwise
    /// (the finiteness check folded into the pass, one operation per link).
    pub(crate) fn outward(&mut self, joints: &impl Joints<A>, qdd: &mut [f64]) -> f64 {
        let qdd = &mut qdd[..self.links.len() - 1];
        let mut probe = 0.0;
        if self.all_general() {
            for i in 1..self.links.len() {
                probe += self.accelerate(i, joints, qdd) * 0.0;
            }
        } else {
            for k in 0..self.general.len() {
                probe += self.accelerate(self.general[k], joints, qdd) * 0.0;
            }
        }
        probe
    }

    /// Link `i`'s step of [`outward`](Self::outward); returns `q̈_i`.
    #[inline(always)]
    fn accelerate(&mut self, i: usize, joints: &impl Joints<A>, qdd: &mut [f64]) -> f64 {
        let (head, tail) = self.links.split_at_mut(i);
        let link = &mut tail[0];
        let joint = joints.joint(i);
        let mut a = A::motion_to_child(&head[link.parent].acceleration, &joint.offset);
        A::add_product(&mut a, &joint.velocity_product);
        let qdd_i = (link.effort - A::dot(&link.u, &a)) * link.d_inv;
        a += A::along(&joint.motion, qdd_i);
        link.acceleration = a;
        qdd[i - 1] = qdd_i;
        qdd_i
    }
}

/// Joints as [`Passes::inward_forces`] and its outward pass see them: the
/// same motions and offsets, no velocity products (the system at rest).
pub(crate) struct Quiet<'a, J>(pub(crate) &'a J);

impl<A: Algebra, J: Joints<A>> Joints<A> for Quiet<'_, J> {
    #[inline]
    fn joint(&self, i: usize) -> JointTerms<A> {
        JointTerms { velocity_product: A::zero(), ..self.0.joint(i) }
    }
}
