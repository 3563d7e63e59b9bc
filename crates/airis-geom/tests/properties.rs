//! Property tests of the line-of-sight query, the city generator and user mobility.

use airis_geom::{Building, City, CityConfig, GeomError, LineOfSight, Point2, Point3};
use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Points in `[lo, hi]^2 x [zlo, zhi]`, from the public strategy.
fn point3(lo: f64, hi: f64, zlo: f64, zhi: f64) -> impl Strategy<Value = Point3> {
    airis_geom::strategies::point_in(Point3::new(lo, lo, zlo), Point3::new(hi, hi, zhi))
}

fn city(seed: u64) -> City {
    City::generate(&CityConfig { seed, ..CityConfig::default() }).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn los_query_is_symmetric_in_its_end_points(seed in 0u64..20, a in point3(-250.0, 870.0, 0.0, 130.0), b in point3(-250.0, 870.0, 0.0, 130.0)) {
        let c = city(seed);
        prop_assert_eq!(c.los().is_blocked(&a, &b), c.los().is_blocked(&b, &a));
    }

    #[test]
    fn segment_inside_a_building_is_blocked(seed in 0u64..20, k in 0usize..72, u in prop::array::uniform6(0.01f64..0.99)) {
        let c = city(seed);
        let bd = c.buildings()[k];
        let at = |f: [f64; 3]| Point3::new(
            bd.min.x + f[0] * (bd.max.x - bd.min.x),
            bd.min.y + f[1] * (bd.max.y - bd.min.y),
            bd.min.z + f[2] * (bd.max.z - bd.min.z),
        );
        let (a, b) = (at([u[0], u[1], u[2]]), at([u[3], u[4], u[5]]));
        prop_assert!(c.los().is_blocked(&a, &b));
        prop_assert!(c.los().first_hit(&a, &b).is_some());
    }

    #[test]
    fn segment_above_all_roofs_is_clear(seed in 0u64..20, a in point3(-300.0, 900.0, 70.001, 500.0), b in point3(-300.0, 900.0, 70.001, 500.0)) {
        let c = city(seed);
        prop_assert!(!c.los().is_blocked(&a, &b));
        prop_assert!(c.los().first_hit(&a, &b).is_none());
    }

    #[test]
    fn grid_query_agrees_with_brute_force_on_random_cities(
        c in airis_geom::strategies::city(),
        segs in prop::collection::vec((point3(-100.0, 720.0, 0.0, 90.0), point3(-100.0, 720.0, 0.0, 90.0)), 32),
    ) {
        for (a, b) in &segs {
            let fast = c.los().is_blocked(a, b);
            prop_assert_eq!(fast, c.los().is_blocked_brute_force(a, b));
            let (h, hb) = (c.los().first_hit(a, b), c.los().first_hit_brute_force(a, b));
            prop_assert_eq!(h.is_some(), hb.is_some());
            if let (Some(h), Some(hb)) = (h, hb) {
                prop_assert!((h.t - hb.t).abs() < 1e-12, "t {} vs {}", h.t, hb.t);
            }
        }
    }

    #[test]
    fn grid_query_agrees_with_brute_force_on_axis_aligned_and_ground_segments(
        seed in 0u64..200,
        x in 0.0f64..620.0, y in 0.0f64..620.0, z in 0.0f64..80.0, len in -700.0f64..700.0, axis in 0usize..3,
    ) {
        let c = city(seed);
        let a = Point3::new(x, y, z);
        let mut b = a;
        b[axis] += len;
        prop_assert_eq!(c.los().is_blocked(&a, &b), c.los().is_blocked_brute_force(&a, &b));
    }

    #[test]
    fn users_stay_on_roads_for_any_seed_and_step_count(seed in any::<u64>(), steps in 1usize..3000, speed in 0.1f64..40.0, start in 0usize..5) {
        let c = city(0);
        let starts = [(305.0, 205.0), (305.0, 405.0), (305.0, 105.0), (105.0, 305.0), (505.0, 305.0)];
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (sx, sy) = starts[start];
        let mut w = c.roads().spawn(Point2::new(sx, sy), &mut rng).unwrap();
        for _ in 0..steps {
            c.roads().advance(&mut w, speed, &mut rng);
            prop_assert!(c.roads().is_on_road(&w.position), "off road at {:?}", w.position);
        }
    }
}

#[test]
fn default_city_has_72_buildings_clear_of_roads_within_height_range() {
    let c = city(7);
    assert_eq!(c.buildings().len(), 72);
    for b in c.buildings() {
        assert!(b.height() >= 20.0 && b.height() <= 70.0);
        assert!(b.min.x >= 0.0 && b.max.x <= 620.0 && b.min.y >= 0.0 && b.max.y <= 620.0);
    }
    // from_buildings re-validates: the generated buildings must pass it.
    assert!(City::from_buildings(c.config(), c.buildings().to_vec()).is_ok());
}

#[test]
fn same_seed_gives_same_city_and_other_seed_differs() {
    assert_eq!(city(3).buildings(), city(3).buildings());
    assert_ne!(city(3).buildings(), city(4).buildings());
}

#[test]
fn user_walk_is_reproducible_for_a_seed() {
    let c = city(0);
    let walk = |seed| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut w = c.roads().spawn(Point2::new(305.0, 205.0), &mut rng).unwrap();
        (0..500)
            .map(|_| {
                c.roads().advance(&mut w, 2.0, &mut rng);
                w.position
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(walk(9), walk(9));
    assert_ne!(walk(9), walk(10));
}

#[test]
fn walker_does_not_turn_back_except_at_dead_ends() {
    let c = city(0);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut w = c.roads().spawn(Point2::new(305.0, 205.0), &mut rng).unwrap();
    for _ in 0..5000 {
        let before = w;
        c.roads().advance(&mut w, 100.0, &mut rng); // one node per step on the 100 m grid
        let at_edge = [w.position.x, w.position.y].iter().any(|&v| v == 0.0 || v == 620.0);
        let prev_edge = [before.position.x, before.position.y].iter().any(|&v| v == 0.0 || v == 620.0);
        if w.heading == before.heading.reverse() && !at_edge && !prev_edge {
            // A reversal away from the edges can only follow a dead end inside the step.
            let d = (w.position - before.position).norm();
            assert!(d < 100.0 - 1e-9, "turned back at an intersection: {before:?} -> {w:?}");
        }
    }
}

#[test]
fn roof_edge_graze_counts_as_blocked() {
    let b = Building::new(Point3::new(0.0, 0.0, 0.0), Point3::new(10.0, 10.0, 10.0)).unwrap();
    let los = LineOfSight::new(vec![b]);
    assert!(los.is_blocked(&Point3::new(-5.0, 0.0, 10.0), &Point3::new(15.0, 0.0, 10.0)));
    assert!(!los.is_blocked(&Point3::new(-5.0, 0.0, 10.0 + 1e-9), &Point3::new(15.0, 0.0, 10.0 + 1e-9)));
}

#[test]
fn first_hit_reports_the_nearest_building_from_the_start() {
    let b0 = Building::new(Point3::new(10.0, -1.0, 0.0), Point3::new(12.0, 1.0, 10.0)).unwrap();
    let b1 = Building::new(Point3::new(20.0, -1.0, 0.0), Point3::new(22.0, 1.0, 10.0)).unwrap();
    let los = LineOfSight::new(vec![b1, b0]);
    let (a, b) = (Point3::new(0.0, 0.0, 5.0), Point3::new(30.0, 0.0, 5.0));
    assert_eq!(los.first_hit(&a, &b).unwrap().building, 1);
    assert_eq!(los.first_hit(&b, &a).unwrap().building, 0);
}

#[test]
fn invalid_configs_and_buildings_get_errors_that_name_the_field() {
    let bad = |cfg: CityConfig| City::generate(&cfg).unwrap_err();
    let d = CityConfig::default;
    assert!(
        matches!(bad(CityConfig { size_x_m: -1.0, ..d() }), GeomError::InvalidValue { ref field, .. } if field == "size_x_m")
    );
    assert!(
        matches!(bad(CityConfig { road_width_m: f64::NAN, ..d() }), GeomError::InvalidValue { ref field, .. } if field == "road_width_m")
    );
    assert!(matches!(
        bad(CityConfig { height_min_m: 80.0, ..d() }),
        GeomError::BoundsOrder { min_field: "height_min_m", .. }
    ));
    assert!(matches!(bad(CityConfig { z_min_m: 130.0, ..d() }), GeomError::BoundsOrder { min_field: "z_min_m", .. }));
    assert!(matches!(bad(CityConfig { road_x_m: vec![], ..d() }), GeomError::EmptyGrid { field: "road_x_m" }));
    assert!(matches!(
        bad(CityConfig { road_y_m: vec![300.0, 200.0], ..d() }),
        GeomError::BadRoad { field: "road_y_m", index: 1, .. }
    ));
    // No buildings is an open city: every link is clear.
    let open = City::generate(&CityConfig { buildings_per_block: 0, ..d() }).unwrap();
    assert!(open.buildings().is_empty());
    assert!(!open.los().is_blocked(&Point3::new(-200.0, 0.0, 25.0), &Point3::new(600.0, 600.0, 80.0)));
    assert!(matches!(bad(CityConfig { buildings_per_block: 60, ..d() }), GeomError::BlockTooSmall { .. }));
    let on_road = Building::new(Point3::new(100.0, 10.0, 0.0), Point3::new(120.0, 20.0, 30.0)).unwrap();
    assert!(matches!(
        City::from_buildings(&d(), vec![on_road]).unwrap_err(),
        GeomError::BuildingOnRoad { index: 0, axis: "x", .. }
    ));
    assert!(matches!(
        Building::new(Point3::new(0.0, 0.0, 0.0), Point3::new(-1.0, 1.0, 1.0)),
        Err(GeomError::BadBuilding { .. })
    ));
    assert!(matches!(City::from_json_str(&d(), "{\"buildings\": [").unwrap_err(), GeomError::File(_)));
    assert!(matches!(City::from_json_str(&d(), "").unwrap_err(), GeomError::File(_)));
}

#[test]
fn buildings_round_trip_through_json() {
    let c = city(11);
    let back = City::from_json_str(c.config(), &c.to_json()).unwrap();
    assert!(back.buildings() == c.buildings(), "buildings changed in the JSON round trip");
}

#[test]
fn seventy_thousand_overlapping_buildings_are_indexed_within_bounds_and_answer_exactly() {
    // Every box spans most of the area: a grid of one building per cell would hold
    // about 70,000 x 70,000 entries and wrap its u32 offsets. The index coarsens
    // instead, within its bound, and still answers as the brute force does.
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let buildings: Vec<Building> = (0..70_000)
        .map(|_| {
            let (x, y) = (rng.random_range(0.0..50.0), rng.random_range(0.0..50.0));
            Building {
                min: Point3::new(x, y, 0.0),
                max: Point3::new(x + 900.0, y + 900.0, rng.random_range(5.0..60.0)),
            }
        })
        .collect();
    let los = LineOfSight::new(buildings);
    for (a, b) in [
        (Point3::new(-10.0, -10.0, 30.0), Point3::new(990.0, 990.0, 30.0)),
        (Point3::new(500.0, 500.0, 70.0), Point3::new(600.0, 400.0, 100.0)),
        (Point3::new(-5.0, 500.0, 2.0), Point3::new(-5.0, 100.0, 200.0)),
    ] {
        let (h, hb) = (los.first_hit(&a, &b), los.first_hit_brute_force(&a, &b));
        assert_eq!(h.is_some(), hb.is_some(), "{a:?} -> {b:?}");
        if let (Some(h), Some(hb)) = (h, hb) {
            assert!((h.t - hb.t).abs() < 1e-12, "{a:?} -> {b:?}: t {} against {}", h.t, hb.t);
        }
    }
}
