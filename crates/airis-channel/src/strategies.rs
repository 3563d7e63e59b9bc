//! Proptest strategies for valid channel inputs (the `proptest` feature), so that
//! other research code can property-test its own channel maths (a beamformer, a
//! path-loss model, a rate formula) against airis's, and airis's own property tests
//! use the same generators.
//!
//! | strategy | yields |
//! |---|---|
//! | [`upa`] | a uniform planar array: 1 to 16 rows and columns, spacing 0.1 to 1 wavelength |
//! | [`unit_direction`] | a unit vector (from the IRS towards another node) |
//! | [`channel_config`] | a valid config: a small array, log-distance or UMi path loss, LoS-only or Rician fading |
//! | [`link_geometry`] | a source, an IRS in the default flight box and a ground user, in metres |
//! | [`links`] | a model and its two line-of-sight hops (SU-IRS `g`, IRS-user `h`), drawn from a seed |
//!
//! Property-testing an outside beamforming gain against [`crate::cascaded_gain`]:
//!
//! ```
//! use airis_channel::{Complex64, cascaded_gain, strategies::links};
//! use proptest::prelude::*;
//! use proptest::test_runner::TestRunner;
//! // A user's own gain: the sum of g_i e^{j w_i} h_i with the phases that align every
//! // term, which is the sum of the moduli |g_i| |h_i|.
//! fn my_aligned_gain(g: &[Complex64], h: &[Complex64]) -> f64 {
//!     g.iter().zip(h).map(|(a, b)| a.norm() * b.norm()).sum()
//! }
//! TestRunner::default()
//!     .run(&links(), |(_, g, h)| {
//!         let theta: Vec<Complex64> = g.channel().iter().zip(h.channel())
//!             .map(|(a, b)| Complex64::from_polar(1.0, -(a * b).arg()))
//!             .collect();
//!         let airis = cascaded_gain(g.channel(), &theta, h.channel()).norm();
//!         let mine = my_aligned_gain(g.channel(), h.channel());
//!         prop_assert!((airis - mine).abs() <= 1e-9 * mine.max(1e-300));
//!         Ok(())
//!     })
//!     .unwrap();
//! ```

use crate::{ChannelConfig, ChannelModel, Fading, Link, PathLoss, Upa};
use airis_geom::{Point3, Vector3};
use proptest::prelude::*;
use rand::SeedableRng;

/// A uniform planar array: 1 to 16 rows and columns, spacing 0.1 to 1 wavelength.
pub fn upa() -> impl Strategy<Value = Upa> {
    (1usize..=16, 1usize..=16, 0.1f64..=1.0).prop_map(|(rows, cols, spacing_wavelengths)| Upa {
        rows,
        cols,
        spacing_wavelengths,
    })
}

/// A unit vector, uniform in direction (a normalised Gaussian-free cube sample, away
/// from the origin).
pub fn unit_direction() -> impl Strategy<Value = Vector3> {
    (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0)
        .prop_map(|(x, y, z)| Vector3::new(x, y, z))
        .prop_filter("away from the origin", |v| v.norm() > 1e-3)
        .prop_map(|v| v.normalize())
}

/// A valid channel config: 1 to 12 rows and columns at 0.25 to 0.75 wavelengths; the
/// paper's log-distance path loss with a reference loss of 20 to 40 dB and an exponent
/// of 1.6 to 3.5, or 3GPP UMi street canyon; LoS-only or Rician fading (k 0.1 to 50).
pub fn channel_config() -> impl Strategy<Value = ChannelConfig> {
    let pathloss = prop_oneof![
        (20.0f64..40.0, 1.6f64..3.5).prop_map(|(ref_db, exponent)| PathLoss::LogDistance {
            ref_db,
            ref_distance_m: 1.0,
            exponent
        }),
        Just(PathLoss::UmiStreetCanyon { ut_height_m: 1.5, min_distance_m: 10.0 }),
    ];
    let fading = prop_oneof![Just(Fading::LosOnly), (0.1f64..50.0).prop_map(|k| Fading::Rician { k })];
    (1usize..=12, 1usize..=12, 0.25f64..=0.75, pathloss, fading).prop_map(|(rows, cols, spacing, pathloss, fading)| {
        ChannelConfig { rows, cols, spacing_wavelengths: spacing, pathloss, fading, ..ChannelConfig::default() }
    })
}

/// A source west of the city (as the paper's), an IRS in the default flight box
/// (`[0, 620]^2 x [80, 120]` m) and a user on the ground in the area, in metres.
pub fn link_geometry() -> impl Strategy<Value = (Point3, Point3, Point3)> {
    let source = (-400.0f64..-50.0, -100.0f64..100.0, 10.0f64..40.0);
    let irs = (0.0f64..=620.0, 0.0f64..=620.0, 80.0f64..=120.0);
    let user = (0.0f64..=620.0, 0.0f64..=620.0);
    (source, irs, user)
        .prop_map(|(s, i, u)| (Point3::new(s.0, s.1, s.2), Point3::new(i.0, i.1, i.2), Point3::new(u.0, u.1, 0.0)))
}

/// A model of [`channel_config`] and its two line-of-sight hops for a
/// [`link_geometry`], the fading drawn from a random seed: `(model, g, h)` with `g`
/// the SU-IRS hop and `h` the IRS-user hop.
pub fn links() -> impl Strategy<Value = (ChannelModel, Link, Link)> {
    (channel_config(), link_geometry(), any::<u64>()).prop_map(|(cfg, (su, irs, user), seed)| {
        let model = ChannelModel::new(cfg).expect("channel_config yields valid configs");
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let (mut g, mut h) = (model.link(), model.link());
        model.update_link(&mut g, &irs, &su, true, &mut rng);
        model.update_link(&mut h, &irs, &user, true, &mut rng);
        (model, g, h)
    })
}
