//! Seed sequences: independent child seeds from one root seed.
//!
//! A run with seed `s` needs many RNG streams: one per env copy, one per evaluation
//! episode, one for a random baseline. Deriving them as `s + i` makes streams of
//! neighbouring runs collide (copy 1 of run `s` would be copy 0 of run `s + 1`).
//! [`child_seed`] instead hashes `(root, purpose, index)` through SplitMix64's
//! finaliser (a bijection of 64-bit words), in the spirit of NumPy's `SeedSequence`:
//! children of different roots, purposes or indices are distinct in practice, and a
//! test checks that no two `(run, purpose, index)` triples of a large grid share a seed.
//!
//! Within one episode the UAV-IRS env splits its reset seed again into three streams
//! (start state, user mobility, fading), so that the users' paths are fixed by the
//! seed whatever the UAV does.

/// What a child seed is for; each purpose has its own family of streams.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SeedPurpose {
    /// The episode stream of training env copy `index`.
    TrainEnv,
    /// Deterministic evaluation episode `index`.
    Evaluation,
    /// Episode `index` of a random-policy baseline.
    Baseline,
    /// An episode's start state (the UAV's start and the users' first headings),
    /// derived from the episode's reset seed (index 0).
    EpisodeStart,
    /// An episode's user mobility (the users' turns at road nodes).
    UserMobility,
    /// An episode's fading draws (and random IRS phases).
    Fading,
    /// Held-out evaluation episode `index`, shared by every run and planner (root
    /// [`HELD_OUT_ROOT`]).
    HeldOut,
    /// Episode `index` a teacher flies to demonstrate a warm start.
    Demonstration,
    /// An episode's channel-estimate errors (`[channel.irs] csi_error_variance`),
    /// derived from the episode's reset seed (index 0).
    CsiError,
}

/// The root of the held-out evaluation episodes: episode `k` of the evaluation
/// protocol is reset with `child_seed(HELD_OUT_ROOT, HeldOut, k)`, the same for
/// every run, variant and planner, and disjoint from the training streams.
pub const HELD_OUT_ROOT: u64 = 0x6865_6c64_2d6f_7574;

impl SeedPurpose {
    fn tag(self) -> u64 {
        match self {
            Self::TrainEnv => 0x7472_6169_6e00_0001,
            Self::Evaluation => 0x6576_616c_0000_0002,
            Self::Baseline => 0x6261_7365_0000_0003,
            Self::EpisodeStart => 0x7374_6172_7400_0004,
            Self::UserMobility => 0x6d6f_6269_6c00_0005,
            Self::Fading => 0x6661_6469_6e00_0006,
            Self::HeldOut => 0x6865_6c64_0000_0007,
            Self::Demonstration => 0x6465_6d6f_0000_0008,
            Self::CsiError => 0x6373_6965_7272_0009,
        }
    }
}

/// SplitMix64's finaliser: a bijection of `u64` with full avalanche.
pub fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The seed of stream `index` for `purpose` under the run seed `root`.
///
/// ```
/// use airis_env::seeding::{SeedPurpose, child_seed};
/// let a = child_seed(1, SeedPurpose::TrainEnv, 1);
/// let b = child_seed(2, SeedPurpose::TrainEnv, 0);
/// assert_ne!(a, b); // `seed + i` would give both the seed 2
/// assert_eq!(a, child_seed(1, SeedPurpose::TrainEnv, 1)); // and it is a pure function
/// ```
pub fn child_seed(root: u64, purpose: SeedPurpose, index: u64) -> u64 {
    splitmix64(splitmix64(splitmix64(root) ^ purpose.tag()) ^ index)
}
