//! The stress test's random numbers: xoshiro256** seeded by SplitMix64 from one `u64` seed.
//!
//! Written out here (twenty lines) instead of taken from a crate so that a seed names the same
//! scene and input schedule forever: `rand`'s generators may change their streams between
//! versions, and a failure report that lists seeds must stay reproducible. Not cryptographic.

/// A small, fast, reproducible generator (Blackman & Vigna's xoshiro256**).
pub struct Rng {
    s: [u64; 4],
}

impl Rng {
    /// The generator of one seed; different seeds give unrelated streams (SplitMix64 expansion).
    pub fn new(seed: u64) -> Self {
        let mut z = seed;
        let mut next = || {
            z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut x = z;
            x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            x ^ (x >> 31)
        };
        Rng {
            s: [next(), next(), next(), next()],
        }
    }

    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let out = s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        out
    }

    /// Uniform in [0, 1) with 53 random bits.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [a, b).
    pub fn uniform(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.unit()
    }

    /// Log-uniform in [a, b), a > 0: every decade equally likely.
    pub fn log_uniform(&mut self, a: f64, b: f64) -> f64 {
        (self.uniform(a.ln(), b.ln())).exp()
    }

    /// True with probability p.
    pub fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }

    /// Uniform integer in [a, b] (inclusive).
    pub fn int(&mut self, a: usize, b: usize) -> usize {
        a + (self.next_u64() % (b - a + 1) as u64) as usize
    }

    /// Log-uniform integer in [a, b] (inclusive), a ≥ 1.
    pub fn log_int(&mut self, a: usize, b: usize) -> usize {
        let x = self.log_uniform(a as f64, b as f64 + 1.0).floor() as usize;
        x.clamp(a, b)
    }

    /// ±1 with equal probability.
    pub fn sign(&mut self) -> f64 {
        if self.chance(0.5) {
            1.0
        } else {
            -1.0
        }
    }

    /// A uniformly distributed unit vector.
    pub fn unit_vector(&mut self) -> [f64; 3] {
        loop {
            let v = [
                self.uniform(-1.0, 1.0),
                self.uniform(-1.0, 1.0),
                self.uniform(-1.0, 1.0),
            ];
            let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if n > 1e-3 && n <= 1.0 {
                return [v[0] / n, v[1] / n, v[2] / n];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Rng;

    /// Guards reproducibility: the first outputs of seed 0 are those of the reference algorithm
    /// (SplitMix64 seeding, xoshiro256**; computed independently), so a change of the generator,
    /// which would silently renumber every seed of the reports, fails here.
    #[test]
    fn seed_zero_stream_matches_the_reference() {
        let mut r = Rng::new(0);
        let first: Vec<u64> = (0..3).map(|_| r.next_u64()).collect();
        assert_eq!(
            first,
            [
                11091344671253066420,
                13793997310169335082,
                1900383378846508768
            ]
        );
        assert_ne!(Rng::new(1).next_u64(), first[0]);
        let u = Rng::new(7).unit();
        assert!((0.0..1.0).contains(&u));
    }
}
