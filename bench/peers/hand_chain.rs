// The n-link pendulum chain's M and f written by hand: the benchmark's floor for operation
// counts and right-hand-side time (`cargo xtask bench` compiles it beside the generated file;
// `tests/it/hand_chain.rs` checks it against the generated 12-link chain). Plain Rust with no
// crate of its own, included by both.
//
// The chain of `lagrange_syntax::families::pendulum_chain(n)`: point masses m_k at the ends of
// links l_k, absolute angles θ_k from the downward vertical, joint dampers c_k on θ̇_k − θ̇_(k−1)
// and joint torques τ_k acting on link k and reacting on link k − 1. With μ_k = Σ_(j≥k) m_j,
// the mass beyond joint k,
//   M_ij = μ_max(i,j) l_i l_j cos(θ_i − θ_j),
//   f_i  = −Σ_j μ_max(i,j) l_i l_j sin(θ_i − θ_j) θ̇_j² − g μ_i l_i sin θ_i
//          − c_i (θ̇_i − θ̇_(i−1)) + c_(i+1) (θ̇_(i+1) − θ̇_i) + τ_i − τ_(i+1),
// from T = ½ Σ_k m_k |Σ_(i≤k) l_i θ̇_i (cos θ_i, sin θ_i)|² and V = −g Σ_k m_k Σ_(i≤k) l_i cos θ_i
// (d/dt ∂T/∂θ̇_i − ∂T/∂θ_i = Σ_j M_ij θ̈_j + Σ_j μ l_i l_j sin(θ_i − θ_j) θ̇_j²).

/// The arithmetic the hand-written equations use, so that they can run on `f64` and on
/// [`CountedReal`], which counts operations as the benchmark counts the generated code's
/// (one per binary operation, negation and function call).
pub trait HandReal:
    Copy
    + std::ops::Add<Output = Self>
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<Output = Self>
    + std::ops::Neg<Output = Self>
{
    fn constant(value: f64) -> Self;
    fn sin(self) -> Self;
    fn cos(self) -> Self;
}

impl HandReal for f64 {
    fn constant(value: f64) -> f64 {
        value
    }
    fn sin(self) -> f64 {
        f64::sin(self)
    }
    fn cos(self) -> f64 {
        f64::cos(self)
    }
}

thread_local! {
    static HAND_OPERATIONS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// An `f64` that counts the operations done on it (per thread).
#[derive(Clone, Copy, Debug)]
pub struct CountedReal(pub f64);

impl CountedReal {
    /// The operations counted on this thread since the last call, and a restart of the count.
    pub fn take_count() -> usize {
        HAND_OPERATIONS.with(|count| count.replace(0))
    }
}

fn count_one() {
    HAND_OPERATIONS.with(|count| count.set(count.get() + 1));
}

impl std::ops::Add for CountedReal {
    type Output = CountedReal;
    fn add(self, other: CountedReal) -> CountedReal {
        count_one();
        CountedReal(self.0 + other.0)
    }
}

impl std::ops::Sub for CountedReal {
    type Output = CountedReal;
    fn sub(self, other: CountedReal) -> CountedReal {
        count_one();
        CountedReal(self.0 - other.0)
    }
}

impl std::ops::Mul for CountedReal {
    type Output = CountedReal;
    fn mul(self, other: CountedReal) -> CountedReal {
        count_one();
        CountedReal(self.0 * other.0)
    }
}

impl std::ops::Neg for CountedReal {
    type Output = CountedReal;
    fn neg(self) -> CountedReal {
        count_one();
        CountedReal(-self.0)
    }
}

impl HandReal for CountedReal {
    fn constant(value: f64) -> CountedReal {
        CountedReal(value)
    }
    fn sin(self) -> CountedReal {
        count_one();
        CountedReal(self.0.sin())
    }
    fn cos(self) -> CountedReal {
        count_one();
        CountedReal(self.0.cos())
    }
}

/// The chain's parameters: gravity, and per link its mass, length and joint damper.
#[derive(Clone, Debug)]
pub struct HandChain<const N: usize> {
    pub g: f64,
    pub masses: [f64; N],
    pub lengths: [f64; N],
    pub dampers: [f64; N],
}

impl<const N: usize> HandChain<N> {
    /// `(M, f)` at angles `q`, rates `q_dot` and joint torques `torque`, row-major M.
    pub fn mass_and_forcing<R: HandReal>(&self, q: &[R; N], q_dot: &[R; N], torque: &[R; N]) -> ([[R; N]; N], [R; N]) {
        let zero = R::constant(0.0);
        let constant = |values: &[f64; N]| values.map(R::constant);
        let (masses, lengths, dampers, g) = (constant(&self.masses), constant(&self.lengths), constant(&self.dampers), R::constant(self.g));
        let (sin, cos) = (q.map(R::sin), q.map(R::cos));
        // μ_k, then μ_k l_k (what every entry of column k ≥ row needs).
        let mut beyond = masses;
        for k in (0..N.saturating_sub(1)).rev() {
            beyond[k] = beyond[k + 1] + masses[k];
        }
        let mut beyond_length = [zero; N];
        for k in 0..N {
            beyond_length[k] = beyond[k] * lengths[k];
        }
        let rate_squared = q_dot.map(|rate| rate * rate);
        let mut mass = [[zero; N]; N];
        let mut forcing = [zero; N];
        for i in 0..N {
            // Gravity, damping and torques.
            let relative = if i == 0 { q_dot[0] } else { q_dot[i] - q_dot[i - 1] };
            let mut own = torque[i] - dampers[i] * relative - g * beyond_length[i] * sin[i];
            if i + 1 < N {
                own = own + dampers[i + 1] * (q_dot[i + 1] - q_dot[i]) - torque[i + 1];
            }
            forcing[i] = own;
            mass[i][i] = lengths[i] * beyond_length[i];
        }
        for i in 0..N {
            for j in i + 1..N {
                let weight = lengths[i] * beyond_length[j];
                let cos_difference = cos[i] * cos[j] + sin[i] * sin[j];
                let sin_difference = sin[i] * cos[j] - cos[i] * sin[j];
                mass[i][j] = weight * cos_difference;
                mass[j][i] = mass[i][j];
                // sin(θ_j − θ_i) = −sin(θ_i − θ_j) for row j.
                let coupling = weight * sin_difference;
                forcing[i] = forcing[i] - coupling * rate_squared[j];
                forcing[j] = forcing[j] + coupling * rate_squared[i];
            }
        }
        (mass, forcing)
    }

    /// The operations of one evaluation of [`HandChain::mass_and_forcing`].
    pub fn operations(&self) -> usize {
        let values = |offset: f64| std::array::from_fn::<CountedReal, N, _>(|i| CountedReal(offset + 0.1 * i as f64));
        let _ = CountedReal::take_count();
        let _ = self.mass_and_forcing(&values(0.3), &values(-0.2), &values(0.1));
        CountedReal::take_count()
    }

    /// `q̈ = M⁻¹ f` by the runtime's solver (the one generated right-hand sides use).
    pub fn accelerations(&self, q: &[f64; N], q_dot: &[f64; N], torque: &[f64; N]) -> Result<[f64; N], lagrange_runtime::Error> {
        let (mass, forcing) = self.mass_and_forcing(q, q_dot, torque);
        let mass = lagrange_runtime::nalgebra::SMatrix::<f64, N, N>::from_fn(|i, j| mass[i][j]);
        let forcing = lagrange_runtime::nalgebra::SVector::<f64, N>::from_column_slice(&forcing);
        let solved = lagrange_runtime::linear::solve_symmetric(mass, &forcing)?;
        Ok(std::array::from_fn(|i| solved[i]))
    }
}
