//! The articulated-body passes of the forward dynamics
//! (`docs/recursive.md`, sections 3 and 5), generic over the [`Algebra`].

use vehsim_model::DynamicsError;

use crate::algebra::Algebra;

/// One body's inputs and intermediate terms, kept together.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Link<A: Algebra> {
    /// The parent's index (0 for the basebody itself).
    pub(crate) parent: usize,
    /// In: the rigid inertia about the origin; out: the articulated one.
    pub(crate) inertia: A::Inertia,
    /// In: velocity-product force minus the applied one; out: `p^A`.
    pub(crate) bias: A::Vector,
    /// `S_i`: the joint's motion per unit rate.
    pub(crate) motion: A::Vector,
    /// `c_i`: the joint's velocity-product acceleration.
    pub(crate) velocity_product: A::Vector,
    /// `r_{p,i}`.
    pub(crate) offset: A::Offset,
    /// `τ_i`: the joint's generalized force (springs, dampers).
    pub(crate) tau: f64,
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
}

impl<A: Algebra> Passes<A> {
    pub(crate) fn new(parents: &[usize], zero_inertia: A::Inertia, zero_offset: A::Offset) -> Self {
        let links = parents
            .iter()
            .map(|&parent| Link {
                parent,
                inertia: zero_inertia,
                bias: A::zero(),
                motion: A::zero(),
                velocity_product: A::zero(),
                offset: zero_offset,
                tau: 0.0,
                acceleration: A::zero(),
                u: A::zero(),
                d_inv: 0.0,
                effort: 0.0,
            })
            .collect();
        Self { links }
    }

    /// Inward, leaves first: `U = I^A S`, `D = Sᵀ U`, `u = τ - Sᵀ p^A`;
    /// the parent gets `Xᵀ (I^A - U Uᵀ/D) X` and `Xᵀ (p^A + I^a c + U u/D)`.
    pub(crate) fn inward(&mut self) -> Result<(), DynamicsError> {
        for i in (1..self.links.len()).rev() {
            let (head, tail) = self.links.split_at_mut(i);
            let link = &mut tail[0];
            let ia = link.inertia;
            let u = A::apply(&ia, &link.motion);
            let d = A::dot(&link.motion, &u);
            if d.is_nan() || d <= 0.0 {
                return Err(DynamicsError::Singular { matrix: "articulated inertia of a joint" });
            }
            let d_inv = 1.0 / d;
            let effort = link.tau - A::dot(&link.motion, &link.bias);
            let c = link.velocity_product;
            // p^a = p^A + I^A c + U (u - Uᵀ c) / D
            let mut passed = link.bias;
            passed += A::apply(&ia, &c);
            passed += u * ((effort - A::dot(&u, &c)) * d_inv);
            let mut articulated = ia;
            A::remove(&mut articulated, &u, d_inv);
            (link.u, link.d_inv, link.effort) = (u, d_inv, effort);
            let parent = &mut head[link.parent];
            parent.bias += A::force_to_parent(&passed, &link.offset);
            A::add_shifted(&mut parent.inertia, &articulated, &link.offset);
        }
        Ok(())
    }

    /// Outward from the basebody's acceleration (`links[0].acceleration`):
    /// `a_i = X a_p + c_i`, `q̈_i = (u_i - U_iᵀ a_i)/D_i`, `a_i += S_i q̈_i`;
    /// `q̈_i` goes to `qdd[i - 1]`.
    pub(crate) fn outward(&mut self, qdd: &mut [f64]) {
        for (i, out) in qdd.iter_mut().enumerate().take(self.links.len() - 1) {
            let (head, tail) = self.links.split_at_mut(i + 1);
            let link = &mut tail[0];
            let mut a = A::motion_to_child(&head[link.parent].acceleration, &link.offset);
            a += link.velocity_product;
            let qdd_i = (link.effort - A::dot(&link.u, &a)) * link.d_inv;
            a += link.motion * qdd_i;
            link.acceleration = a;
            *out = qdd_i;
        }
    }
}
