//! Sampling designs of a campaign's dispersions (`mc --sampling random|lhs|sobol`).
//!
//! `random` draws each dispersed quantity from its own stream ([`super::draws::draw`]).
//! `lhs` and `sobol` give each dispersed quantity a dimension of a design instead: a uniform
//! u in (0, 1) for each run, mapped through the quantity's inverse CDF
//! ([`crate::scenario::dispersion::Distribution::inverse_cdf`]). Random processes that are
//! not dispersions (turbulence, the wind offset profile, sensor noise) keep their own streams
//! whatever the design.
//!
//! - **Latin hypercube** (`lhs`): in every dimension the N runs of the campaign fall one in
//!   each of N equal strata of (0, 1): run k lies in stratum pi(k), pi a permutation of 0..N
//!   keyed by (seed, N, name), jittered uniformly within it by the run's own stream. The
//!   permutation is a keyed hash bijection (Kensler, "Correlated Multi-Jittered Sampling",
//!   Pixar technical memo 13-01, 2013), so run k's value needs no table and does not depend
//!   on the thread count or the shard. It depends on N, the campaign's total run count: a
//!   slice `--runs-range A..B` of an LHS campaign must give the same `--runs`.
//! - **Scrambled Sobol** (`sobol`): run k is point k of a Sobol sequence (Joe & Kuo's
//!   `new-joe-kuo-6.21201` direction numbers), each dimension Owen-scrambled by a hash keyed
//!   by (seed, name) (Burley, "Practical Hash-based Owen Scrambling", JCGT 9(4), 2020). The
//!   sequence is extensible: the first 2^m runs of any campaign are a (t, m, s)-net, and a
//!   longer campaign only adds points.
//!
//! Dimensions are assigned in the order of the dispersed inputs (the runs.csv columns), so
//! the quantities a scenario disperses take the best-distributed first Sobol dimensions.

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::run::rng::named_stream;

/// How the dispersions of a campaign's runs are sampled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Sampling {
    /// Independent pseudo-random draws per run and quantity.
    #[default]
    Random,
    /// Latin hypercube over the campaign's total run count.
    Lhs,
    /// Owen-scrambled Sobol sequence.
    Sobol,
}

impl Sampling {
    /// The name used on the command line and in the output files.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Random => "random",
            Self::Lhs => "lhs",
            Self::Sobol => "sobol",
        }
    }

    /// Whether this is the default (`random`), which output files leave unsaid.
    pub fn is_random(&self) -> bool {
        *self == Self::Random
    }
}

impl std::str::FromStr for Sampling {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "random" => Ok(Self::Random),
            "lhs" => Ok(Self::Lhs),
            "sobol" => Ok(Self::Sobol),
            _ => Err(format!("`{s}`: expected random, lhs or sobol")),
        }
    }
}

/// The most runs an `lhs` or `sobol` design indexes (32-bit strata and sequence indices).
pub const MAX_DESIGN_RUNS: u64 = 1 << 32;

/// The most dimensions (dispersed scalar quantities) a Sobol design has direction numbers for.
pub const SOBOL_DIMENSIONS: usize = 1 + JOE_KUO.len();

/// The design of a campaign: its sampling, seed and total run count (`--runs`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Design {
    /// The sampling.
    pub sampling: Sampling,
    /// Campaign seed.
    pub seed: u64,
    /// Total runs of the campaign (the LHS strata count).
    pub runs: u64,
}

impl Design {
    /// The pseudo-random design of campaign `seed` (today's draws).
    pub fn random(seed: u64) -> Self {
        Self {
            sampling: Sampling::Random,
            seed,
            runs: MAX_DESIGN_RUNS,
        }
    }

    /// The uniform in (0, 1) of dimension `dim` (the quantity `name`) for run `run`, or
    /// `None` for the random design (whose quantities draw from their own streams).
    pub fn uniform(&self, run: u64, dim: usize, name: &str) -> Option<f64> {
        match self.sampling {
            Sampling::Random => None,
            Sampling::Lhs => {
                let n = self.runs.min(MAX_DESIGN_RUNS);
                let key = splitmix64(self.seed ^ fnv1a(name) ^ splitmix64(n)) as u32;
                // n = 2^32 does not fit a u32: every run is then its own stratum already.
                let stratum = if n == MAX_DESIGN_RUNS {
                    run as u32 as f64
                } else {
                    f64::from(permute(run as u32, n as u32, key))
                };
                let jitter: f64 = named_stream(self.seed ^ LHS_JITTER, run, name).random();
                Some((stratum + jitter) / n as f64)
            }
            Sampling::Sobol => {
                let key = splitmix64(self.seed ^ fnv1a(name) ^ SOBOL_SCRAMBLE) as u32;
                let x = owen_scramble(sobol(run as u32, dim), key);
                // The cell's centre: never 0 or 1, where an inverse CDF is infinite.
                Some((f64::from(x) + 0.5) / 4_294_967_296.0)
            }
        }
    }
}

/// Seed tags that keep the designs' keys apart from the random draws' streams.
const LHS_JITTER: u64 = 0x4C48_535F_4A49_5454;
const SOBOL_SCRAMBLE: u64 = 0x534F_424F_4C5F_5343;

fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn fnv1a(name: &str) -> u64 {
    let mut h: u64 = 0xCBF2_9CE4_8422_2325;
    for b in name.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01B3);
    }
    h
}

/// A permutation of 0..n (n >= 1) keyed by `key`: Kensler's hash, every step a bijection of
/// the smallest power-of-two range holding n (xor, odd multiplier, xorshift), walked until
/// it lands below n.
pub fn permute(mut i: u32, n: u32, key: u32) -> u32 {
    let mut w = n.wrapping_sub(1);
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    loop {
        i ^= key;
        i = i.wrapping_mul(0xe170_893d);
        i ^= key >> 16;
        i ^= (i & w) >> 4;
        i ^= key >> 8;
        i = i.wrapping_mul(0x0929_eb3f);
        i ^= key >> 23;
        i ^= (i & w) >> 1;
        i = i.wrapping_mul(1 | key >> 27);
        i = i.wrapping_mul(0x6935_fa69);
        i ^= (i & w) >> 11;
        i = i.wrapping_mul(0x74dc_b303);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0x9e50_1cc3);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0xc860_a3df);
        i &= w;
        i ^= i >> 5;
        if i < n {
            return ((u64::from(i) + u64::from(key)) % u64::from(n)) as u32;
        }
    }
}

/// Joe & Kuo's `new-joe-kuo-6.21201` parameters of Sobol dimensions 2, 3, ...: the degree s
/// of the primitive polynomial, its coefficients a, and the initial direction numbers m_1..m_s.
const JOE_KUO: [(u32, u32, &[u32]); 31] = [
    (1, 0, &[1]),
    (2, 1, &[1, 3]),
    (3, 1, &[1, 3, 1]),
    (3, 2, &[1, 1, 1]),
    (4, 1, &[1, 1, 3, 3]),
    (4, 4, &[1, 3, 5, 13]),
    (5, 2, &[1, 1, 5, 5, 17]),
    (5, 4, &[1, 1, 5, 5, 5]),
    (5, 7, &[1, 1, 7, 11, 19]),
    (5, 11, &[1, 1, 5, 1, 1]),
    (5, 13, &[1, 1, 1, 3, 11]),
    (5, 14, &[1, 3, 5, 5, 31]),
    (6, 1, &[1, 3, 3, 9, 7, 49]),
    (6, 13, &[1, 1, 1, 15, 21, 21]),
    (6, 16, &[1, 3, 1, 13, 27, 49]),
    (6, 19, &[1, 1, 1, 15, 7, 5]),
    (6, 22, &[1, 3, 1, 15, 13, 25]),
    (6, 25, &[1, 1, 5, 5, 19, 61]),
    (7, 1, &[1, 3, 7, 11, 23, 15, 103]),
    (7, 4, &[1, 3, 7, 13, 13, 15, 69]),
    (7, 7, &[1, 1, 3, 13, 7, 35, 63]),
    (7, 8, &[1, 3, 5, 9, 1, 25, 53]),
    (7, 14, &[1, 3, 1, 13, 9, 35, 107]),
    (7, 19, &[1, 3, 1, 5, 27, 61, 31]),
    (7, 21, &[1, 1, 5, 11, 19, 41, 61]),
    (7, 28, &[1, 3, 5, 3, 3, 13, 69]),
    (7, 31, &[1, 1, 7, 13, 1, 19, 1]),
    (7, 32, &[1, 3, 7, 5, 13, 19, 59]),
    (7, 37, &[1, 1, 3, 9, 25, 29, 41]),
    (7, 41, &[1, 3, 5, 13, 23, 1, 55]),
    (7, 42, &[1, 3, 7, 3, 13, 59, 17]),
];

/// The 32 direction numbers of every Sobol dimension, built once.
fn directions() -> &'static [[u32; 32]; SOBOL_DIMENSIONS] {
    static TABLE: std::sync::OnceLock<[[u32; 32]; SOBOL_DIMENSIONS]> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        let mut v = [[0u32; 32]; SOBOL_DIMENSIONS];
        for (k, d) in v[0].iter_mut().enumerate() {
            *d = 1 << (31 - k);
        }
        for (j, &(s, a, m)) in JOE_KUO.iter().enumerate() {
            let s = s as usize;
            let dim = &mut v[j + 1];
            for k in 0..32 {
                dim[k] = if k < s {
                    m[k] << (31 - k)
                } else {
                    let mut x = dim[k - s] ^ (dim[k - s] >> s);
                    for l in 1..s {
                        if (a >> (s - 1 - l)) & 1 == 1 {
                            x ^= dim[k - l];
                        }
                    }
                    x
                };
            }
        }
        v
    })
}

/// Point `index` of Sobol dimension `dim` (0-based, below [`SOBOL_DIMENSIONS`]), as a 32-bit
/// binary fraction.
pub fn sobol(index: u32, dim: usize) -> u32 {
    let v = &directions()[dim];
    let mut x = 0;
    let mut i = index;
    let mut k = 0;
    while i != 0 {
        if i & 1 == 1 {
            x ^= v[k];
        }
        i >>= 1;
        k += 1;
    }
    x
}

/// Owen's nested uniform scramble of a 32-bit binary fraction, approximated by Burley's hash
/// (a permutation of each digit that depends only on the digits above it).
pub fn owen_scramble(x: u32, key: u32) -> u32 {
    let mut v = x.reverse_bits();
    v = v.wrapping_add(key);
    v ^= v.wrapping_mul(0x6c50_b47c);
    v ^= v.wrapping_mul(0xb82f_1e52);
    v ^= v.wrapping_mul(0xc7af_e638);
    v ^= v.wrapping_mul(0x8d22_f6e6);
    v.reverse_bits()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permute_is_a_bijection_for_every_size() {
        for n in [1u32, 2, 3, 7, 100, 400, 1000, 1024, 1025] {
            for key in [0u32, 1, 0xDEAD_BEEF] {
                let mut seen = vec![false; n as usize];
                for i in 0..n {
                    let p = permute(i, n, key);
                    assert!(p < n && !seen[p as usize], "n {n} key {key} i {i}");
                    seen[p as usize] = true;
                }
            }
        }
    }

    #[test]
    fn lhs_hits_every_stratum_once_per_dimension() {
        for n in [1u64, 10, 400, 1000] {
            let d = Design {
                sampling: Sampling::Lhs,
                seed: 42,
                runs: n,
            };
            for (dim, name) in ["wind_speed_scale", "lift_scale", "drag_scale"]
                .iter()
                .enumerate()
            {
                let mut hits = vec![0u32; n as usize];
                for run in 0..n {
                    let u = d.uniform(run, dim, name).unwrap();
                    assert!(u > 0.0 && u < 1.0);
                    hits[(u * n as f64) as usize] += 1;
                }
                assert!(hits.iter().all(|&h| h == 1), "n {n} {name}");
            }
        }
        // The dimensions are permuted independently: two columns of 400 are not the same.
        let d = Design {
            sampling: Sampling::Lhs,
            seed: 42,
            runs: 400,
        };
        let same = (0..400)
            .filter(|&r| {
                let a = (d.uniform(r, 0, "a").unwrap() * 400.0) as u32;
                let b = (d.uniform(r, 1, "b").unwrap() * 400.0) as u32;
                a == b
            })
            .count();
        // Two independent permutations share about one fixed point; 10 would be p < 1e-6.
        assert!(same < 10, "{same}");
    }

    #[test]
    fn sobol_first_points_are_the_known_sequence() {
        // Dimension 2 (s = 1, m = 1): 0, 1/2, 1/4, 3/4, 3/8, 7/8, 1/8, 5/8 (Joe & Kuo's
        // Gray-code-free order, index k the XOR of the direction numbers of k's set bits).
        let f = |i, d| f64::from(sobol(i, d)) / 4_294_967_296.0;
        let dim1: Vec<f64> = (0..4).map(|i| f(i, 0)).collect();
        assert_eq!(dim1, [0.0, 0.5, 0.25, 0.75]);
        let dim2: Vec<f64> = (0..4).map(|i| f(i, 1)).collect();
        assert_eq!(dim2, [0.0, 0.5, 0.75, 0.25]);
    }

    /// Owen-scrambled Sobol points keep their net property: the first 2^m points put exactly
    /// one in each of the 2^m equal intervals of every dimension, and exactly 2^(m - a - b) in
    /// each elementary box [i/2^a, (i+1)/2^a) x [j/2^b, (j+1)/2^b) of dimensions 1 and 2 (a
    /// (0, m, 2)-net). Every later block of 2^m aligned runs does the same.
    #[test]
    fn scrambled_sobol_is_balanced() {
        let d = Design {
            sampling: Sampling::Sobol,
            seed: 9,
            runs: 0,
        };
        let m = 9;
        let n = 1u64 << m;
        for block in 0..2u64 {
            let runs = block * n..(block + 1) * n;
            for dim in 0..SOBOL_DIMENSIONS {
                let mut hits = vec![0u32; n as usize];
                for run in runs.clone() {
                    let u = d.uniform(run, dim, &format!("q{dim}")).unwrap();
                    hits[(u * n as f64) as usize] += 1;
                }
                assert!(hits.iter().all(|&h| h == 1), "dimension {dim}");
            }
            for a in 0..=m {
                let b = m - a;
                let mut boxes = vec![0u32; n as usize];
                for run in runs.clone() {
                    let x = (d.uniform(run, 0, "q0").unwrap() * (1u64 << a) as f64) as u64;
                    let y = (d.uniform(run, 1, "q1").unwrap() * (1u64 << b) as f64) as u64;
                    boxes[(x * (1 << b) + y) as usize] += 1;
                }
                assert!(boxes.iter().all(|&h| h == 1), "box {a} x {b}");
            }
        }
    }

    /// Low discrepancy in all dimensions at once: the mean of a smooth function of 12
    /// uniforms converges faster than Monte Carlo's 1/sqrt(n). f = prod(1 + (u - 1/2)) has
    /// mean 1 and variance (13/12)^12 - 1 = 1.61: at n = 1024 random sampling's error is 0.040
    /// (one sigma), and the RMS error over 16 seeds would be 0.040 +- 0.007. The scrambled
    /// Sobol design's RMS error must be below half of that (0.02: more than 5 sigma below
    /// Monte Carlo's; a reference implementation of the same design gives 0.007 over 20
    /// seeds, most of it from the pairs of dimensions).
    #[test]
    fn sobol_integrates_a_12_dimensional_product_accurately() {
        let n = 1024;
        let seeds = 16;
        let sum_sq: f64 = (0..seeds)
            .map(|seed| {
                let d = Design {
                    sampling: Sampling::Sobol,
                    seed,
                    runs: 0,
                };
                let mean = (0..n)
                    .map(|run| {
                        (0..12)
                            .map(|dim| 0.5 + d.uniform(run, dim, &format!("q{dim}")).unwrap())
                            .product::<f64>()
                    })
                    .sum::<f64>()
                    / n as f64;
                (mean - 1.0).powi(2)
            })
            .sum();
        let rms = (sum_sq / seeds as f64).sqrt();
        assert!(rms < 0.02, "{rms}");
    }

    #[test]
    fn random_has_no_design_and_names_round_trip() {
        assert_eq!(Design::random(1).uniform(0, 0, "x"), None);
        for s in [Sampling::Random, Sampling::Lhs, Sampling::Sobol] {
            assert_eq!(s.as_str().parse::<Sampling>(), Ok(s));
        }
        assert!("halton".parse::<Sampling>().unwrap_err().contains("halton"));
    }
}
