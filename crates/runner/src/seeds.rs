//! Seed derivation: every random stream of a run (excitation, noise, clustering restarts) gets its
//! own seed, derived from the scenario's master seed and a fixed path of labels, so that results
//! do not depend on the order in which parallel work runs.

/// A named random stream of the protocol.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stream {
    /// Excitation of the identification record.
    IdentExcitation,
    /// Noise of the identification record.
    IdentNoise,
    /// Excitation of the validation record.
    ValExcitation,
    /// Noise of the validation record.
    ValNoise,
    /// Excitation of a calibration trajectory.
    CalExcitation,
    /// Noise of a calibration seed.
    CalNoise,
    /// Excitation of a test trajectory.
    TestExcitation,
    /// Noise of a test seed.
    TestNoise,
    /// Noise of a false-alarm seed.
    FalseAlarmNoise,
    /// Clustering restarts.
    Clustering,
    /// Process disturbances of the identification record.
    IdentProcess,
    /// Process disturbances of the validation record.
    ValProcess,
    /// Process disturbances of a calibration seed.
    CalProcess,
    /// Process disturbances of a test seed.
    TestProcess,
    /// Process disturbances of a false-alarm seed.
    FalseAlarmProcess,
    /// Block draws of the moving-block bootstrap (threshold calibration from measured data).
    Bootstrap,
}

impl Stream {
    fn tag(self) -> u64 {
        match self {
            Stream::IdentExcitation => 1,
            Stream::IdentNoise => 2,
            Stream::ValExcitation => 3,
            Stream::ValNoise => 4,
            Stream::CalExcitation => 5,
            Stream::CalNoise => 6,
            Stream::TestExcitation => 7,
            Stream::TestNoise => 8,
            Stream::FalseAlarmNoise => 9,
            Stream::Clustering => 10,
            Stream::IdentProcess => 11,
            Stream::ValProcess => 12,
            Stream::CalProcess => 13,
            Stream::TestProcess => 14,
            Stream::FalseAlarmProcess => 15,
            Stream::Bootstrap => 16,
        }
    }

    /// The process-disturbance stream that goes with a measurement-noise stream: a seed's plant
    /// realisation and its noise share their indices.
    #[must_use]
    pub fn process_of(self) -> Stream {
        match self {
            Stream::IdentNoise | Stream::IdentExcitation | Stream::IdentProcess => {
                Stream::IdentProcess
            }
            Stream::ValNoise | Stream::ValExcitation | Stream::ValProcess => Stream::ValProcess,
            Stream::CalNoise | Stream::CalExcitation | Stream::CalProcess => Stream::CalProcess,
            Stream::FalseAlarmNoise | Stream::FalseAlarmProcess => Stream::FalseAlarmProcess,
            Stream::TestNoise
            | Stream::TestExcitation
            | Stream::TestProcess
            | Stream::Clustering
            | Stream::Bootstrap => Stream::TestProcess,
        }
    }
}

/// SplitMix64 finaliser: a bijective, well-mixing map of 64-bit words.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of `stream` at `indices` (e.g. load index, realisation, seed index) under `master`.
///
/// The noise streams deliberately do not depend on the noise scale, so the regime study compares
/// designs on common random numbers.
#[must_use]
pub fn derive(master: u64, stream: Stream, indices: &[u64]) -> u64 {
    let mut state = mix(master ^ mix(stream.tag()));
    for &idx in indices {
        state = mix(state ^ mix(idx.wrapping_add(0x5851_F42D_4C95_7F2D)));
    }
    state
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_and_indices_give_distinct_seeds() {
        let mut seen = std::collections::BTreeSet::new();
        for stream in [Stream::CalNoise, Stream::TestNoise, Stream::FalseAlarmNoise] {
            for load in 0..3 {
                for seed in 0..100 {
                    assert!(seen.insert(derive(7, stream, &[load, seed])));
                }
            }
        }
        assert_eq!(
            derive(7, Stream::IdentNoise, &[]),
            derive(7, Stream::IdentNoise, &[])
        );
        assert_ne!(
            derive(7, Stream::IdentNoise, &[]),
            derive(8, Stream::IdentNoise, &[])
        );
        assert_ne!(
            derive(7, Stream::IdentNoise, &[1, 2]),
            derive(7, Stream::IdentNoise, &[2, 1])
        );
    }
}
