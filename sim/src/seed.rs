//! Seeds derived from structured inputs (a run seed, a skill, a match index), decorrelated by
//! SplitMix64 so that neighbouring inputs give unrelated streams.

pub fn derive_seed(parts: &[u64]) -> u64 {
    let mut z = 0x9e37_79b9_7f4a_7c15u64;
    for &part in parts {
        z = (z ^ part).wrapping_add(0x9e37_79b9_7f4a_7c15);
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
    }
    z
}

/// The random streams of a training run, each derived from (run seed, stream id, ...): the ids
/// are fixed, since changing one changes every run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u64)]
pub enum Stream {
    /// A match's own generator (the shot draws), by (seed, stream, match index).
    Match = 1,
    /// A match's exploration coin and random actions, by (seed, stream, match index).
    Exploration = 2,
    /// The replay sampling of a `local` run, by (seed, stream, match index).
    LocalSampling = 3,
    /// The network's initial weights, by (seed, stream).
    Network = 4,
    /// The replay sampling of a service run, by (seed, stream, matches done when it started).
    ServiceSampling = 5,
    /// A match's draw of its opponent from a run's sparring pool, by (seed, stream, match index).
    Opponent = 6,
    /// A match's coin for which decisions its actor sends (`PhaseShares`), by (seed, stream,
    /// match index).
    Keep = 7,
    /// A match's coin and random shots for an exploring network opponent (a league member's,
    /// `Sparring::league_epsilon`), by (seed, stream, match index).
    RivalExploration = 8,
    /// A training match's starting fatigues where they are drawn (`StartFatigue::Uniform`), by
    /// (seed, stream, match index).
    StartFatigue = 9,
}

impl Stream {
    /// The seed of this stream under `seed`, further keyed by `index`.
    pub fn seed(self, seed: u64, index: &[u64]) -> u64 {
        let mut parts = Vec::with_capacity(2 + index.len());
        parts.extend([seed, self as u64]);
        parts.extend_from_slice(index);
        derive_seed(&parts)
    }
}
