//! Counter-based random numbers: Philox4x32-10 (Salmon, Moraes, Dror & Shaw, "Parallel random
//! numbers: as easy as 1, 2, 3", SC'11; the Random123 library). The output is a pure function of
//! a 64-bit key (the user's `--seed`) and a 128-bit counter, so trajectory `id`'s numbers for a
//! parameter depend only on `(seed, id, parameter, draw)`: not on the batch size, the backend,
//! the shard count or the order in which trajectories are computed.

const M0: u32 = 0xD251_1F53;
const M1: u32 = 0xCD9E_8D57;
const W0: u32 = 0x9E37_79B9;
const W1: u32 = 0xBB67_AE85;

#[inline]
fn mulhilo(a: u32, b: u32) -> (u32, u32) {
    let p = a as u64 * b as u64;
    ((p >> 32) as u32, p as u32)
}

/// The Philox4x32 bijection with 10 rounds: maps a 128-bit `counter` under a 64-bit `key` to 128
/// pseudo-random bits. Matches Random123's `philox4x32_10`.
pub fn philox4x32_10(counter: [u32; 4], key: [u32; 2]) -> [u32; 4] {
    let mut c = counter;
    let mut k = key;
    for round in 0..10 {
        if round > 0 {
            k[0] = k[0].wrapping_add(W0);
            k[1] = k[1].wrapping_add(W1);
        }
        let (hi0, lo0) = mulhilo(M0, c[0]);
        let (hi1, lo1) = mulhilo(M1, c[2]);
        c = [hi1 ^ c[1] ^ k[0], lo1, hi0 ^ c[3] ^ k[1], lo0];
    }
    c
}

/// The random stream of one `(seed, trajectory id, parameter)`: draw `d` is the `d`-th 64-bit
/// word of it. Stateless; cheap to create.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Stream {
    key: [u32; 2],
    id: u64,
    parameter: u32,
}

impl Stream {
    /// The stream of `parameter` (a stable small integer per parameter name) of trajectory `id`.
    pub fn new(seed: u64, id: u64, parameter: u32) -> Self {
        Stream {
            key: [seed as u32, (seed >> 32) as u32],
            id,
            parameter,
        }
    }

    /// Two independent 64-bit words for block `block` (draws `2 block` and `2 block + 1`).
    pub fn block(&self, block: u32) -> [u64; 2] {
        let r = philox4x32_10(
            [
                self.id as u32,
                (self.id >> 32) as u32,
                self.parameter,
                block,
            ],
            self.key,
        );
        [
            (r[0] as u64) | ((r[1] as u64) << 32),
            (r[2] as u64) | ((r[3] as u64) << 32),
        ]
    }

    /// Two uniform numbers in the open interval `(0, 1)` from block `block` (53-bit resolution).
    pub fn uniform_pair(&self, block: u32) -> [f64; 2] {
        let [a, b] = self.block(block);
        [to_open_unit(a), to_open_unit(b)]
    }

    /// A standard normal number from block `block` (Box–Muller on the block's uniform pair).
    pub fn standard_normal(&self, block: u32) -> f64 {
        let [u1, u2] = self.uniform_pair(block);
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

/// Map 64 random bits to `(0, 1)`: the top 53 bits, offset by half a unit so neither end occurs.
pub fn to_open_unit(bits: u64) -> f64 {
    ((bits >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Known-answer vectors of Random123 1.09, `kat_vectors`, lines `philox4x32 10`.
    #[test]
    fn philox_known_answers() {
        assert_eq!(
            philox4x32_10([0, 0, 0, 0], [0, 0]),
            [0x6627e8d5, 0xe169c58d, 0xbc57ac4c, 0x9b00dbd8]
        );
        assert_eq!(
            philox4x32_10([u32::MAX; 4], [u32::MAX; 2]),
            [0x408f276d, 0x41c83b0e, 0xa20bc7c6, 0x6d5451fd]
        );
        assert_eq!(
            philox4x32_10(
                [0x243f6a88, 0x85a308d3, 0x13198a2e, 0x03707344],
                [0xa4093822, 0x299f31d0]
            ),
            [0xd16cfe09, 0x94fdcceb, 0x5001e420, 0x24126ea1]
        );
    }

    #[test]
    fn uniform_is_open_and_moments_match() {
        // 2e5 draws: mean 1/2 and variance 1/12 within 5 standard errors.
        let n = 100_000u64;
        let (mut s, mut s2) = (0.0, 0.0);
        for id in 0..n {
            for u in Stream::new(7, id, 3).uniform_pair(0) {
                assert!(u > 0.0 && u < 1.0);
                s += u;
                s2 += u * u;
            }
        }
        let m = s / (2 * n) as f64;
        let var = s2 / (2 * n) as f64 - m * m;
        let se = (1.0f64 / 12.0 / (2 * n) as f64).sqrt();
        assert!((m - 0.5).abs() < 5.0 * se, "mean {m}");
        assert!((var - 1.0 / 12.0).abs() < 1e-3, "variance {var}");
    }

    #[test]
    fn normal_moments() {
        let n = 100_000u64;
        let (mut s, mut s2) = (0.0, 0.0);
        for id in 0..n {
            let z = Stream::new(11, id, 0).standard_normal(0);
            s += z;
            s2 += z * z;
        }
        let m = s / n as f64;
        let var = s2 / n as f64 - m * m;
        // Standard error of the mean 1/sqrt(n) = 0.0032; of the variance sqrt(2/n) = 0.0045.
        assert!(m.abs() < 0.016, "mean {m}");
        assert!((var - 1.0).abs() < 0.023, "variance {var}");
    }

    #[test]
    fn streams_differ_by_seed_id_and_parameter() {
        let a = Stream::new(1, 5, 0).block(0);
        assert_ne!(a, Stream::new(2, 5, 0).block(0));
        assert_ne!(a, Stream::new(1, 6, 0).block(0));
        assert_ne!(a, Stream::new(1, 5, 1).block(0));
        assert_ne!(a, Stream::new(1, 5, 0).block(1));
        assert_eq!(a, Stream::new(1, 5, 0).block(0));
    }
}
