//! Time integration of `ẋ = f(t, x)`, knowing nothing of mechanics.
//!
//! An [`OdeSystem`] says how long its state is and writes `f(t, x)` into a
//! caller's buffer; it may also project the state back onto a manifold
//! after each step (the Cartesian formulation's constraint projection).
//! [`Rk4`] is the classical fourth-order Runge-Kutta method with a fixed
//! step, the paper's integrator; its stage buffers are allocated once, so a
//! step allocates nothing.
//!
//! ```
//! use vehsim_integrate::{OdeSystem, Rk4};
//!
//! /// ẍ = -x as a first-order system.
//! struct Oscillator;
//! impl OdeSystem for Oscillator {
//!     type Error = std::convert::Infallible;
//!     fn dimension(&self) -> usize { 2 }
//!     fn derivative(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), Self::Error> {
//!         dx[0] = x[1];
//!         dx[1] = -x[0];
//!         Ok(())
//!     }
//! }
//!
//! let mut rk4 = Rk4::new(2);
//! let mut x = [1.0, 0.0];
//! let h = 0.01;
//! for n in 0..628 {
//!     rk4.step(&mut Oscillator, n as f64 * h, &mut x, h)?;
//! }
//! assert!((x[0] - (6.28f64).cos()).abs() < 1e-9);
//! # Ok::<(), std::convert::Infallible>(())
//! ```

use serde::{Deserialize, Serialize};

/// A first-order system `ẋ = f(t, x)`: the seam between a time integrator and
/// whatever it integrates.
pub trait OdeSystem {
    /// Why an evaluation can fail (a singular matrix, a non-physical state).
    type Error;

    /// The length of the state `x`.
    fn dimension(&self) -> usize;

    /// Writes `f(t, x)` into `dx` (both of length [`dimension`](Self::dimension)).
    ///
    /// # Errors
    /// When `f` cannot be evaluated at `(t, x)`.
    fn derivative(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), Self::Error>;

    /// Called with the state after every completed step, to project it back
    /// onto the system's manifold (constraints); does nothing by default.
    ///
    /// # Errors
    /// When the projection fails.
    fn project(&mut self, _t: f64, _x: &mut [f64]) -> Result<(), Self::Error> {
        Ok(())
    }
}

/// How the positions `q` of a [`SecondOrder`] system move with its
/// velocities `v`: `q̇ = Q(q) v`. The positions may outnumber the
/// velocities (a unit quaternion's four numbers for three angular
/// velocities) and may carry a constraint of their own that a step ends by
/// restoring (the quaternion's norm).
pub trait Configuration {
    /// The number of positions.
    fn positions(&self) -> usize;

    /// The number of velocities.
    fn velocities(&self) -> usize;

    /// Writes `q̇ = Q(q) v` into `dq`.
    fn position_rate(&self, q: &[f64], v: &[f64], dq: &mut [f64]);

    /// Restores the positions' own constraints after a step; nothing by
    /// default.
    fn normalize(&self, _q: &mut [f64]) {}
}

/// A second-order system `q̇ = Q(q) v`, `v̇ = a(t, q, v)`: an [`OdeSystem`]
/// on the state `x = [q, v]` (a blanket implementation writes the wiring
/// once). What the system implements is the acceleration; its
/// [`Configuration`] says how the positions move.
pub trait SecondOrder {
    /// Why an acceleration cannot be evaluated.
    type Error;

    /// The positions and their rates.
    type Configuration: Configuration + ?Sized;

    /// The system's configuration.
    fn configuration(&self) -> &Self::Configuration;

    /// Writes `a(t, q, v)` into `a` (of length
    /// [`Configuration::velocities`]).
    ///
    /// # Errors
    /// When the acceleration cannot be evaluated at `(t, q, v)`.
    fn acceleration(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        a: &mut [f64],
    ) -> Result<(), Self::Error>;

    /// Ends a step at `(q, v)`: by default the positions' own constraints
    /// restored ([`Configuration::normalize`]); a system with constraints
    /// of its own (closed loops) projects the state onto them here.
    ///
    /// # Errors
    /// When the state cannot be brought back onto the constraints.
    fn end_step(&mut self, q: &mut [f64], _v: &mut [f64]) -> Result<(), Self::Error> {
        self.configuration().normalize(q);
        Ok(())
    }
}

impl<S: SecondOrder> OdeSystem for S {
    type Error = S::Error;

    fn dimension(&self) -> usize {
        let c = self.configuration();
        c.positions() + c.velocities()
    }

    /// `[q̇, v̇] = [Q(q) v, a(t, q, v)]`.
    #[inline]
    fn derivative(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), S::Error> {
        let nq = self.configuration().positions();
        let (q, v) = x.split_at(nq);
        let (dq, dv) = dx.split_at_mut(nq);
        self.acceleration(t, q, v, dv)?;
        self.configuration().position_rate(q, v, dq);
        Ok(())
    }

    /// [`SecondOrder::end_step`] on the state's positions and velocities.
    fn project(&mut self, _t: f64, x: &mut [f64]) -> Result<(), S::Error> {
        let (q, v) = x.split_at_mut(self.configuration().positions());
        self.end_step(q, v)
    }
}

/// Which time integrator a run uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum IntegratorKind {
    /// Classical fourth-order Runge-Kutta with a fixed step ([`Rk4`]).
    #[default]
    Rk4,
}

impl IntegratorKind {
    /// The method's short name, as in messages (`RK4`).
    pub const fn name(self) -> &'static str {
        match self {
            Self::Rk4 => "RK4",
        }
    }

    /// `|R(z)|`, the modulus of the amplification factor of one step on
    /// the test equation `ẋ = λ x` with `z = h λ = re + i im`: the method
    /// is stable for that mode when it is at most 1. For classical RK4,
    /// `R(z) = 1 + z + z²/2 + z³/6 + z⁴/24`.
    pub fn amplification(self, re: f64, im: f64) -> f64 {
        match self {
            Self::Rk4 => {
                // Horner in complex arithmetic: (((z/24 + 1/6) z + 1/2) z + 1) z + 1.
                let (mut a, mut b) = (re / 24.0, im / 24.0);
                for c in [1.0 / 6.0, 0.5, 1.0] {
                    a += c;
                    (a, b) = (a * re - b * im, a * im + b * re);
                }
                (a + 1.0).hypot(b)
            }
        }
    }

    /// The largest fixed step for which the mode with eigenvalue
    /// `λ = re + i im` (`re <= 0`, 1/s) stays bounded: where the ray `h λ`
    /// leaves the method's stability region. Infinite for `λ = 0`, zero for
    /// a growing mode (`re > 0`), which no step makes stable, and for a
    /// non-finite `λ` (a mode too fast to represent).
    ///
    /// For classical RK4 the region reaches `h |λ| = 2.785` on the negative
    /// real axis and `2√2` on the imaginary axis.
    pub fn stable_step(self, re: f64, im: f64) -> f64 {
        let modulus = re.hypot(im);
        if modulus == 0.0 {
            return f64::INFINITY;
        }
        if re > 0.0 || !modulus.is_finite() {
            return 0.0;
        }
        let (u, v) = (re / modulus, im / modulus);
        let unstable = |r: f64| self.amplification(r * u, r * v) > 1.0 + 1e-12;
        // Scan out from the origin to the first unstable radius, then bisect:
        // the region's boundary is crossed once along the ray for the
        // explicit Runge-Kutta methods here, but scanning guards against a
        // bisection that jumps over a thin unstable lobe.
        let (mut lo, mut hi) = (0.0, f64::NAN);
        for k in 1..=400 {
            let r = k as f64 * 0.01;
            if unstable(r) {
                hi = r;
                break;
            }
            lo = r;
        }
        if hi.is_nan() {
            return f64::INFINITY; // stable along the whole scanned ray
        }
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if unstable(mid) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        lo / modulus
    }
}

/// The classical fourth-order Runge-Kutta method with a fixed step.
///
/// ```text
/// k1 = f(t, x)
/// k2 = f(t + h/2, x + h/2 k1)
/// k3 = f(t + h/2, x + h/2 k2)
/// k4 = f(t + h, x + h k3)
/// x ← x + h/6 (k1 + 2 k2 + 2 k3 + k4)
/// ```
///
/// Four evaluations per step; after a step, [`start_derivative`](Self::start_derivative)
/// still holds `k1`, the derivative at the step's starting state, so a caller
/// recording `f` at every step's start needs no extra evaluation.
#[derive(Debug, Clone)]
pub struct Rk4 {
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    stage: Vec<f64>,
}

impl Rk4 {
    /// Stage buffers for states of length `dimension`.
    pub fn new(dimension: usize) -> Self {
        let v = || vec![0.0; dimension];
        Self { k1: v(), k2: v(), k3: v(), k4: v(), stage: v() }
    }

    /// Advances `x` from `t` to `t + h`, then lets the system project it.
    ///
    /// # Errors
    /// The first failed evaluation or projection; `x` is then unchanged
    /// (when an evaluation failed) or holds the unprojected new state.
    ///
    /// # Panics
    /// If `x` does not have the length given to [`Rk4::new`].
    pub fn step<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t: f64,
        x: &mut [f64],
        h: f64,
    ) -> Result<(), S::Error> {
        self.stages(system, t, x, h)?;
        let sixth = h / 6.0;
        let (k1, k2, k3, k4) = self.slopes(x.len());
        for i in 0..x.len() {
            x[i] += increment(sixth, k1[i], k2[i], k3[i], k4[i]);
        }
        system.project(t + h, x)
    }

    /// As [`step`](Self::step), leaving `x` as it is and writing the new
    /// state into `next`: a caller that still needs the starting state
    /// (to record it beside [`start_derivative`](Self::start_derivative))
    /// swaps two buffers instead of copying one.
    ///
    /// # Errors
    /// The first failed evaluation or projection (then `next` holds no
    /// meaningful state).
    ///
    /// # Panics
    /// If `x` or `next` does not have the length given to [`Rk4::new`].
    pub fn step_to<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t: f64,
        x: &[f64],
        next: &mut [f64],
        h: f64,
    ) -> Result<(), S::Error> {
        assert_eq!(next.len(), x.len(), "state length");
        self.stages(system, t, x, h)?;
        let sixth = h / 6.0;
        let (k1, k2, k3, k4) = self.slopes(x.len());
        let next = &mut next[..x.len()];
        for i in 0..x.len() {
            next[i] = x[i] + increment(sixth, k1[i], k2[i], k3[i], k4[i]);
        }
        system.project(t + h, next)
    }

    /// `k1` ... `k4` of the step from `x` at `t`.
    #[inline]
    fn stages<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t: f64,
        x: &[f64],
        h: f64,
    ) -> Result<(), S::Error> {
        assert_eq!(x.len(), self.k1.len(), "state length");
        let half = 0.5 * h;
        system.derivative(t, x, &mut self.k1)?;
        axpy(&mut self.stage, x, half, &self.k1);
        system.derivative(t + half, &self.stage, &mut self.k2)?;
        axpy(&mut self.stage, x, half, &self.k2);
        system.derivative(t + half, &self.stage, &mut self.k3)?;
        axpy(&mut self.stage, x, h, &self.k3);
        system.derivative(t + h, &self.stage, &mut self.k4)
    }

    /// The four slopes, each cut to length `n`: indexing slices of one
    /// length lets the compiler drop the bounds checks and vectorize the
    /// combination; a four-way zip does neither.
    #[inline]
    fn slopes(&self, n: usize) -> (&[f64], &[f64], &[f64], &[f64]) {
        (&self.k1[..n], &self.k2[..n], &self.k3[..n], &self.k4[..n])
    }

    /// `k1` of the last step: `f` at the state the step started from.
    pub fn start_derivative(&self) -> &[f64] {
        &self.k1
    }
}

/// RK4's increment of one component: `h/6 (k1 + 2 k2 + 2 k3 + k4)`,
/// with `sixth = h/6`.
#[inline]
fn increment(sixth: f64, k1: f64, k2: f64, k3: f64, k4: f64) -> f64 {
    sixth * (k1 + 2.0 * (k2 + k3) + k4)
}

/// `out = x + a y`.
#[inline]
fn axpy(out: &mut [f64], x: &[f64], a: f64, y: &[f64]) {
    let n = out.len();
    let (x, y) = (&x[..n], &y[..n]);
    for i in 0..n {
        out[i] = x[i] + a * y[i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A smooth nonlinear test problem with a known solution:
    /// `ẋ = -2 t x²`, `x(0) = 1`, so `x(t) = 1 / (1 + t²)`.
    struct Rational;
    impl OdeSystem for Rational {
        type Error = std::convert::Infallible;
        fn dimension(&self) -> usize {
            1
        }
        fn derivative(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), Self::Error> {
            dx[0] = -2.0 * t * x[0] * x[0];
            Ok(())
        }
    }

    fn error_at_two(steps: usize) -> f64 {
        let h = 2.0 / steps as f64;
        let mut rk4 = Rk4::new(1);
        let mut x = [1.0];
        for n in 0..steps {
            rk4.step(&mut Rational, n as f64 * h, &mut x, h).unwrap();
        }
        (x[0] - 0.2).abs()
    }

    /// Fourth order: halving the step divides the error by about 16.
    #[test]
    fn rk4_converges_with_order_four() {
        let errors: Vec<f64> = [20, 40, 80, 160].iter().map(|&n| error_at_two(n)).collect();
        for pair in errors.windows(2) {
            let ratio = pair[0] / pair[1];
            assert!((14.0..18.5).contains(&ratio), "error ratio {ratio} (errors {errors:?})");
        }
        assert!(errors[3] < 1e-8);
    }

    /// A point turning on the unit circle at rate `v`: the position is the
    /// two numbers `(cos θ, sin θ)` (more positions than velocities), its
    /// rate `(-sin θ, cos θ) v`, its own constraint the unit norm.
    struct Circle;
    struct CircleConfiguration;
    impl Configuration for CircleConfiguration {
        fn positions(&self) -> usize {
            2
        }
        fn velocities(&self) -> usize {
            1
        }
        fn position_rate(&self, q: &[f64], v: &[f64], dq: &mut [f64]) {
            dq[0] = -q[1] * v[0];
            dq[1] = q[0] * v[0];
        }
        fn normalize(&self, q: &mut [f64]) {
            let norm = q[0].hypot(q[1]);
            q.iter_mut().for_each(|x| *x /= norm);
        }
    }
    impl SecondOrder for Circle {
        type Error = std::convert::Infallible;
        type Configuration = CircleConfiguration;
        fn configuration(&self) -> &CircleConfiguration {
            &CircleConfiguration
        }
        /// `v̇ = -sin θ`: a pendulum.
        fn acceleration(
            &mut self,
            _t: f64,
            q: &[f64],
            _v: &[f64],
            a: &mut [f64],
        ) -> Result<(), Self::Error> {
            a[0] = -q[1];
            Ok(())
        }
    }

    /// The blanket `OdeSystem` of a `SecondOrder` system: the state
    /// `[q, v]`, `[Q(q) v, a]` as its derivative, the norm restored by
    /// `project`; integrated, it follows the pendulum's angle form.
    #[test]
    fn a_second_order_system_is_an_ode_system_on_positions_then_velocities() {
        assert_eq!(Circle.dimension(), 3);
        let mut dx = [0.0; 3];
        let theta = 0.3f64;
        Circle.derivative(0.0, &[theta.cos(), theta.sin(), 2.0], &mut dx).unwrap();
        assert_eq!(dx, [-theta.sin() * 2.0, theta.cos() * 2.0, -theta.sin()]);
        let mut x = [3.0, 4.0, 1.0];
        Circle.project(0.0, &mut x).unwrap();
        assert_eq!(x, [0.6, 0.8, 1.0]);

        /// The same pendulum in `(θ, θ̇)`.
        struct Angle;
        impl OdeSystem for Angle {
            type Error = std::convert::Infallible;
            fn dimension(&self) -> usize {
                2
            }
            fn derivative(
                &mut self,
                _t: f64,
                x: &[f64],
                dx: &mut [f64],
            ) -> Result<(), Self::Error> {
                dx[0] = x[1];
                dx[1] = -x[0].sin();
                Ok(())
            }
        }
        let h = 0.01;
        let (mut circle, mut angle) = ([1.0, 0.0, 1.0], [0.0, 1.0]);
        let (mut rk_circle, mut rk_angle) = (Rk4::new(3), Rk4::new(2));
        for n in 0..300 {
            rk_circle.step(&mut Circle, n as f64 * h, &mut circle, h).unwrap();
            rk_angle.step(&mut Angle, n as f64 * h, &mut angle, h).unwrap();
        }
        assert!((circle[0] - angle[0].cos()).abs() < 1e-8, "{circle:?} {angle:?}");
        assert!((circle[1] - angle[0].sin()).abs() < 1e-8, "{circle:?} {angle:?}");
        assert!((circle[2] - angle[1]).abs() < 1e-8, "{circle:?} {angle:?}");
    }

    /// `start_derivative` is `f` at the step's starting state.
    #[test]
    fn start_derivative_is_k1() {
        let mut rk4 = Rk4::new(1);
        let mut x = [0.5];
        rk4.step(&mut Rational, 1.0, &mut x, 0.1).unwrap();
        assert_eq!(rk4.start_derivative(), &[-2.0 * 1.0 * 0.25]);
    }

    /// `step_to` takes the step `step` takes, into the other buffer.
    #[test]
    fn step_to_leaves_the_start_and_matches_step() {
        let (mut rk4, mut x) = (Rk4::new(1), [0.5]);
        let mut next = [0.0];
        rk4.step_to(&mut Rational, 1.0, &x, &mut next, 0.1).unwrap();
        let k1 = rk4.start_derivative()[0];
        rk4.step(&mut Rational, 1.0, &mut x, 0.1).unwrap();
        assert_eq!(next, x);
        assert_eq!(k1, -0.5);
        assert!(next[0] != 0.5);
    }

    /// A projection runs after the step, on the new state.
    #[test]
    fn projection_follows_each_step() {
        struct Clamped;
        impl OdeSystem for Clamped {
            type Error = &'static str;
            fn dimension(&self) -> usize {
                1
            }
            fn derivative(&mut self, _: f64, _: &[f64], dx: &mut [f64]) -> Result<(), Self::Error> {
                dx[0] = 1.0;
                Ok(())
            }
            fn project(&mut self, _: f64, x: &mut [f64]) -> Result<(), Self::Error> {
                x[0] = x[0].min(0.25);
                Ok(())
            }
        }
        let mut rk4 = Rk4::new(1);
        let mut x = [0.0];
        for _ in 0..5 {
            rk4.step(&mut Clamped, 0.0, &mut x, 0.1).unwrap();
        }
        assert_eq!(x, [0.25]);
    }

    #[test]
    fn rk4_stability_region_on_the_axes() {
        let rk4 = IntegratorKind::Rk4;
        // |R(z)| = |1 + z + z²/2 + z³/6 + z⁴/24| crosses 1 at z ≈ -2.7853
        // on the real axis and at z = ±2√2 i on the imaginary axis.
        let r = |z: f64| 1.0 + z + z * z / 2.0 + z.powi(3) / 6.0 + z.powi(4) / 24.0;
        assert!((rk4.amplification(-1.3, 0.0) - r(-1.3).abs()).abs() < 1e-15);
        let real = rk4.stable_step(-1.0, 0.0);
        assert!((real - 2.785_293_563).abs() < 1e-8, "{real}");
        assert!(r(-real + 1e-6).abs() < 1.0 && r(-real - 1e-6).abs() > 1.0);
        let imaginary = rk4.stable_step(0.0, 10.0);
        assert!((imaginary - 8f64.sqrt() / 10.0).abs() < 1e-9, "{imaginary}");
        assert_eq!(rk4.stable_step(0.0, 0.0), f64::INFINITY);
        assert_eq!(rk4.stable_step(1.0, 1.0), 0.0);
        assert_eq!(rk4.stable_step(f64::NAN, 1.0), 0.0);
        assert_eq!(rk4.stable_step(f64::NEG_INFINITY, 0.0), 0.0);
    }

    #[test]
    fn rk4_stable_step_matches_the_oscillator_it_integrates() {
        // A damped oscillator ẍ + 2ζω ẋ + ω² x = 0 just inside and just
        // outside the predicted step: bounded, then growing.
        struct Damped(f64, f64);
        impl OdeSystem for Damped {
            type Error = std::convert::Infallible;
            fn dimension(&self) -> usize {
                2
            }
            fn derivative(&mut self, _: f64, x: &[f64], dx: &mut [f64]) -> Result<(), Self::Error> {
                dx[0] = x[1];
                dx[1] = -self.1 * self.1 * x[0] - 2.0 * self.0 * self.1 * x[1];
                Ok(())
            }
        }
        let (zeta, omega) = (0.25_f64, 100.0_f64);
        let (re, im) = (-zeta * omega, omega * (1.0 - zeta * zeta).sqrt());
        let h = IntegratorKind::Rk4.stable_step(re, im);
        let amplitude_after = |h: f64| {
            let mut rk4 = Rk4::new(2);
            let mut x = [1.0, 0.0];
            for n in 0..500 {
                rk4.step(&mut Damped(zeta, omega), n as f64 * h, &mut x, h).unwrap();
            }
            x[0].hypot(x[1] / omega)
        };
        assert!(amplitude_after(0.99 * h) < 1.0);
        assert!(amplitude_after(1.01 * h) > 1e6); // |R| = 1.063 per step
    }
}
