//! Inverse dynamics: the paper's recursive formula as written, Eqs. (33)-(35).

use nalgebra::DMatrix;
use vehsim_kinematics::{Basebody, JointKind};

use crate::Recursive;
use crate::forward::net_wrench;

impl Recursive {
    /// Inverse dynamics by the paper's outward (Eq. 33) and inward (Eq. 34)
    /// iterations and the basebody equation (Eq. 35): the generalized forces
    /// the joints and the basebody must supply for the accelerations `qdd` at
    /// `(q, q̇)`, beyond the external forces on the bodies (weight, tires).
    ///
    /// For each body, outward: `V̇_k, ω̇_k` (Eq. 30), `F_k = m_k V̇_{C_k}`,
    /// `N_k = I_k ω̇_k + ω_k × I_k ω_k`. Inward:
    /// `f_k = f_{k+1} + F_k - F_k^ext`, `n_k = n_{k+1} + N_k - N_k^ext +
    /// r_{kC_k} × (F_k - F_k^ext) + r_{k,k+1} × f_{k+1}` summed over the
    /// children, `τ_k = Uᵀ f_k` (translational) or `Uᵀ n_k` (revolute).
    /// The basebody's entries are the components of `(f_B, n_B)` along its
    /// degrees of freedom.
    ///
    /// At the accelerations of [`forward_dynamics`](Self::forward_dynamics)
    /// the result is the joints' spring and damper forces and zero for the
    /// basebody.
    pub fn inverse_dynamics(&mut self, q: &[f64], v: &[f64], qdd: &[f64], out: &mut [f64]) {
        let model = &*self.model;
        let tree = model.tree();
        let base = tree.basebody();
        tree.update(&mut self.kinematics, q, v);
        model.applied_forces(&self.kinematics, &q[base.nq()..], &v[base.nv()..], &mut self.applied);
        tree.accelerations(&self.kinematics, qdd, &mut self.acceleration);

        // Eq. (32)/(33): each body's net wrench about its origin, minus the
        // external one.
        for (i, body) in model.bodies().iter().enumerate() {
            let k = self.kinematics.body(i);
            let inertia_c = k.rotation * body.inertia * k.rotation.transpose();
            self.wrench[i] = net_wrench(
                body.mass,
                &inertia_c,
                k,
                &self.acceleration[i],
                &self.applied.bodies[i],
            );
        }
        // Eq. (34), leaves first.
        for i in (1..tree.len()).rev() {
            let k = self.kinematics.body(i);
            let f = self.wrench[i];
            out[tree.v_index(i)] = match tree.joint(i).kind {
                JointKind::Translational => k.axis.dot(&f.linear),
                JointKind::Revolute => k.axis.dot(&f.angular),
            };
            let p = tree.topology().parent(i).expect("non-basebody body");
            self.wrench[p] += f.force_to_parent(&k.from_parent);
        }
        // Eq. (35): what is left on the basebody, along its freedoms.
        let f = self.wrench[0];
        match base {
            Basebody::Planar => out[..3].copy_from_slice(&[f.linear.x, f.linear.y, f.angular.z]),
            Basebody::Spatial => {
                // Along the body-axes angular freedoms: W_Bᵀ n_B.
                out[..3].copy_from_slice(f.linear.as_slice());
                let n = self.kinematics.body(0).rotation.tr_mul(&f.angular);
                out[3..6].copy_from_slice(n.as_slice());
            }
        }
    }

    /// The generalized mass matrix implied by the recursive passes: column
    /// `j` is the inverse dynamics at unit acceleration `j` minus that at
    /// zero acceleration (O(n²); for checks, not for simulation).
    pub fn mass_matrix(&mut self, q: &[f64]) -> DMatrix<f64> {
        let n = self.model.dof();
        let v = vec![0.0; n];
        let mut a = vec![0.0; n];
        let (mut bias, mut column) = (vec![0.0; n], vec![0.0; n]);
        self.inverse_dynamics(q, &v, &a, &mut bias);
        let mut m = DMatrix::zeros(n, n);
        for j in 0..n {
            a[j] = 1.0;
            self.inverse_dynamics(q, &v, &a, &mut column);
            a[j] = 0.0;
            for i in 0..n {
                m[(i, j)] = column[i] - bias[i];
            }
        }
        m
    }
}
