//! The benchmark's hand-written chain (`bench/peers/hand_chain.rs`, the floor its operation
//! counts and timings are compared with) against the generated 12-link chain: the same M and f
//! at pseudo-random states, and its operation count as counted by hand.

mod hand {
    include!("../../bench/peers/hand_chain.rs");
}

use hand::HandChain;
use lagrange_models::PendulumChain12;
use lagrange_runtime::nalgebra::SVector;
use lagrange_runtime::traits::Mechanical;

fn chain() -> (PendulumChain12, HandChain<12>) {
    let masses = [1.0, 0.9, 0.8, 0.7, 0.6, 0.5, 0.45, 0.4, 0.35, 0.3, 0.25, 0.2];
    let lengths = [0.9, 0.8, 0.7, 0.65, 0.6, 0.55, 0.5, 0.45, 0.4, 0.35, 0.3, 0.25];
    let dampers = [0.1, 0.2, 0.05, 0.1, 0.2, 0.05, 0.1, 0.2, 0.05, 0.1, 0.2, 0.05];
    let [m1, m2, m3, m4, m5, m6, m7, m8, m9, m10, m11, m12] = masses;
    let [l1, l2, l3, l4, l5, l6, l7, l8, l9, l10, l11, l12] = lengths;
    let [c1, c2, c3, c4, c5, c6, c7, c8, c9, c10, c11, c12] = dampers;
    let generated = PendulumChain12 {
        g: 9.81,
        m1,
        m2,
        m3,
        m4,
        m5,
        m6,
        m7,
        m8,
        m9,
        m10,
        m11,
        m12,
        l1,
        l2,
        l3,
        l4,
        l5,
        l6,
        l7,
        l8,
        l9,
        l10,
        l11,
        l12,
        c1,
        c2,
        c3,
        c4,
        c5,
        c6,
        c7,
        c8,
        c9,
        c10,
        c11,
        c12,
    };
    (generated, HandChain { g: 9.81, masses, lengths, dampers })
}

#[test]
fn the_hand_written_chain_equals_the_generated_one() {
    let (generated, hand) = chain();
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) * 4.0 - 2.0
    };
    for _ in 0..20 {
        let q: [f64; 12] = std::array::from_fn(|_| next());
        let q_dot: [f64; 12] = std::array::from_fn(|_| next());
        let torque: [f64; 12] = std::array::from_fn(|_| next());
        let (mass, forcing) =
            generated.mass_matrix_and_forcing(0.0, &SVector::from(q), &SVector::from(q_dot), &SVector::from(torque));
        let (hand_mass, hand_forcing) = hand.mass_and_forcing(&q, &q_dot, &torque);
        let scale = forcing.amax().max(mass.amax());
        for i in 0..12 {
            assert!(
                (forcing[i] - hand_forcing[i]).abs() <= 1e-12 * scale,
                "f[{i}]: {} vs {}",
                forcing[i],
                hand_forcing[i]
            );
            for j in 0..12 {
                assert!((mass[(i, j)] - hand_mass[i][j]).abs() <= 1e-12 * scale, "M[{i}][{j}]");
            }
        }
        let accelerations =
            generated.accelerations(0.0, &SVector::from(q), &SVector::from(q_dot), &SVector::from(torque)).unwrap();
        let hand_accelerations = hand.accelerations(&q, &q_dot, &torque).unwrap();
        for i in 0..12 {
            assert!((accelerations[i] - hand_accelerations[i]).abs() <= 1e-9 * accelerations.amax());
        }
    }
}

/// The count of one evaluation, by reading the code: 2n sines and cosines, n − 1 additions for
/// the mass sums μ_k, n products μ_k l_k, n squared rates, per link 6 operations (gravity,
/// damping, torque, diagonal of M) plus 5 for its coupling to the next link, and per pair of
/// links 13 (weight, cos and sin of the difference, M_ij, the coupling and its two uses).
#[test]
fn the_hand_written_chain_is_counted_as_the_code_reads() {
    let (_, hand) = chain();
    let n = 12;
    assert_eq!(hand.operations(), 2 * n + (n - 1) + n + n + 6 * n + 5 * (n - 1) + 13 * n * (n - 1) / 2);
}
