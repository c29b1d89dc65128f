use approx::assert_relative_eq;
use proptest::prelude::*;

use crate::*;

const K: f64 = 2.764e5;

fn paper_spring() -> BilinearSpring {
    BilinearSpring { stiffness: K, free_length: 0.5, knee: Some(0.15), stiffness_ratio: 3.0 }
}

fn paper_tire() -> PointFollowerTire {
    PointFollowerTire { radius: 0.6, stiffness: 2.82e5, damping: 925.0 }
}

#[test]
fn spring_is_linear_inside_the_knee_and_stiffer_beyond() {
    let s = paper_spring();
    for dl in [-0.15, -0.1, 0.0, 0.07, 0.15] {
        assert_relative_eq!(s.force(dl), K * dl, max_relative = 1e-15);
    }
    // Both sides of +0.15 and -0.15: continuous, slope k inside and 3k outside.
    let e = 1e-7;
    for knee in [0.15, -0.15] {
        let sign: f64 = if knee > 0.0 { 1.0 } else { -1.0 };
        let inside = knee - sign * e;
        let outside = knee + sign * e;
        assert_relative_eq!(s.force(inside), K * inside, max_relative = 1e-15);
        assert_relative_eq!(
            s.force(outside),
            sign * (0.15 * K + 3.0 * K * e),
            max_relative = 1e-12
        );
        assert!((s.force(outside) - s.force(inside)).abs() < 4.0 * K * 2.0 * e);
        let inner_slope = (s.force(knee - sign * 2.0 * e) - s.force(knee - sign * e)) / (-sign * e);
        let outer_slope = (s.force(knee + sign * 2.0 * e) - s.force(knee + sign * e)) / (sign * e);
        assert_relative_eq!(inner_slope, K, max_relative = 1e-6);
        assert_relative_eq!(outer_slope, 3.0 * K, max_relative = 1e-6);
    }
    assert_relative_eq!(s.force(0.3), 0.15 * K + 3.0 * K * 0.15, max_relative = 1e-15);
    assert_relative_eq!(s.force(-0.3), -(0.15 * K + 3.0 * K * 0.15), max_relative = 1e-15);
    assert_eq!(s.force_at(0.5), 0.0);
    let linear = BilinearSpring { knee: None, ..s };
    assert_relative_eq!(linear.force(0.3), K * 0.3);
}

proptest! {
    /// The potential energy is the integral of the force.
    #[test]
    fn spring_energy_derivative_is_the_force(dl in -0.4..0.4f64) {
        let s = paper_spring();
        let h = 1e-6;
        let de = (s.potential_energy(dl + h) - s.potential_energy(dl - h)) / (2.0 * h);
        prop_assume!((dl.abs() - 0.15).abs() > 2.0 * h);
        prop_assert!((de - s.force(dl)).abs() <= 1e-6 * (1.0 + s.force(dl).abs()));
    }
}

#[test]
fn damper_uses_rebound_in_extension_and_compression_in_compression() {
    let d = AsymmetricDamper { rebound: 1549.8, compression: 4971.0 };
    assert_relative_eq!(d.force(0.2), 1549.8 * 0.2);
    assert_relative_eq!(d.force(-0.2), -4971.0 * 0.2);
    assert_eq!(d.force(0.0), 0.0);
    assert_relative_eq!(d.force(1e-12), 1549.8e-12);
    assert_relative_eq!(d.force(-1e-12), -4971.0e-12);
}

#[test]
fn tire_contact_lift_off_and_never_pulling() {
    let t = paper_tire();
    // Lifted off: centre higher than the radius above the road.
    assert_eq!(t.force(-0.01, -5.0), 0.0);
    assert_eq!(t.force(0.0, 10.0), 0.0);
    // In contact, spring and damper.
    assert_relative_eq!(t.force(0.02, 0.1), 2.82e5 * 0.02 + 925.0 * 0.1);
    // Separating fast: the damper would pull; the force is clipped at zero.
    assert_eq!(t.force(0.001, -1000.0), 0.0);
    // Penetration and rate from road and motion: pen = R - (y - h), pen' = h' ẋ - ẏ.
    let bump = HaversineBump { height: 0.1, length: 1.2, start: 3.2 };
    let x = 3.5;
    let (h, slope) = bump.profile(x);
    let (pen, rate) = t.penetration(&bump, [x, 0.65], [4.0, -0.2]);
    assert_relative_eq!(pen, 0.6 - (0.65 - h));
    assert_relative_eq!(rate, slope * 4.0 + 0.2);
    assert_relative_eq!(t.potential_energy(0.01), 0.5 * 2.82e5 * 1e-4);
    assert_eq!(t.potential_energy(-0.01), 0.0);
}

#[test]
fn bump_shape_and_slope() {
    let b = HaversineBump { height: 0.1, length: 1.2, start: 3.2 };
    assert_eq!(b.profile(3.19), (0.0, 0.0));
    assert_eq!(b.profile(4.41), (0.0, 0.0));
    assert_relative_eq!(b.height(3.2), 0.0);
    assert_relative_eq!(b.height(3.8), 0.1, max_relative = 1e-15);
    assert_relative_eq!(b.height(4.4), 0.0, epsilon = 1e-16);
    for x in [3.3, 3.5, 3.9, 4.3] {
        let h = 1e-6;
        let fd = (b.height(x + h) - b.height(x - h)) / (2.0 * h);
        assert_relative_eq!(b.slope(x), fd, epsilon = 1e-8);
    }
    assert_eq!(FlatRoad.profile(12.0), (0.0, 0.0));
}

#[test]
fn linear_table_interpolates_and_holds_the_ends() {
    let t = RoadTable::new(&[[0.0, 0.0], [1.0, 0.2], [3.0, -0.2]], Interpolation::Linear).unwrap();
    assert_relative_eq!(t.height(0.25), 0.05);
    assert_relative_eq!(t.slope(0.25), 0.2);
    assert_relative_eq!(t.height(2.0), 0.0, epsilon = 1e-16);
    assert_relative_eq!(t.slope(2.0), -0.2);
    assert_eq!(t.profile(-1.0), (0.0, 0.0));
    assert_eq!(t.profile(5.0), (-0.2, 0.0));
    assert_relative_eq!(t.height(1.0), 0.2);
}

#[test]
fn cubic_table_passes_through_its_points_with_continuous_slope() {
    let pts: Vec<[f64; 2]> =
        (0..9).map(|k| [k as f64 * 0.4, (k as f64 * 0.9).sin() * 0.05]).collect();
    let t = RoadTable::new(&pts, Interpolation::Cubic).unwrap();
    for p in &pts {
        assert_relative_eq!(t.height(p[0]), p[1], epsilon = 1e-15);
    }
    for p in &pts[1..pts.len() - 1] {
        let (e, h) = (1e-9, 1e-6);
        assert_relative_eq!(t.slope(p[0] - e), t.slope(p[0] + e), epsilon = 1e-7);
        let fd = (t.height(p[0] + 0.1 + h) - t.height(p[0] + 0.1 - h)) / (2.0 * h);
        assert_relative_eq!(t.slope(p[0] + 0.1), fd, epsilon = 1e-8);
    }
    // A natural spline reproduces a straight line exactly.
    let line: Vec<[f64; 2]> = (0..5).map(|k| [k as f64, 0.3 * k as f64 - 1.0]).collect();
    let t = RoadTable::new(&line, Interpolation::Cubic).unwrap();
    assert_relative_eq!(t.height(2.7), 0.3 * 2.7 - 1.0, epsilon = 1e-14);
    assert_relative_eq!(t.slope(2.7), 0.3, epsilon = 1e-14);
}

#[test]
fn csv_tables_and_their_errors() {
    let t = RoadTable::from_csv(
        "# measured\ndistance,height\n0,0\n\n1.5 ; 0.02\n3\t0\n",
        Interpolation::Linear,
    )
    .unwrap();
    assert_eq!(t.points(), vec![[0.0, 0.0], [1.5, 0.02], [3.0, 0.0]]);
    let e = RoadTable::from_csv("x,h\n0,0\n1,abc\n", Interpolation::Linear).unwrap_err();
    assert_eq!(e.to_string(), "line 3: '1,abc' is not two numbers (distance, height)");
    let e = RoadTable::from_csv("0,0,1\n", Interpolation::Linear).unwrap_err();
    assert_eq!(
        e,
        RoadError::Line {
            line: 1,
            message: "expected 2 columns (distance, height), found 3".into()
        }
    );
    let e = RoadTable::from_csv("x,h\n0,0\n", Interpolation::Linear).unwrap_err();
    assert_eq!(e, RoadError::TooFewPoints(1));
    let e = RoadTable::from_csv("0,0\n2,0\n1,0\n", Interpolation::Cubic).unwrap_err();
    assert_eq!(e, RoadError::NotIncreasing { index: 3, x: 1.0, previous: 2.0 });
    assert!(e.to_string().contains("not greater"));
    let e = RoadTable::new(&[[0.0, 0.0], [1.0, f64::NAN]], Interpolation::Linear).unwrap_err();
    assert!(matches!(e, RoadError::NonFinite { index: 2, .. }));
}

#[test]
fn parameters_are_validated_by_name() {
    let e = BilinearSpring { stiffness: -1.0, ..paper_spring() }.validate().unwrap_err();
    assert_eq!(e.field, "stiffness");
    assert_eq!(e.to_string(), "stiffness must be a positive finite number, got -1");
    assert_eq!(
        BilinearSpring { knee: Some(0.0), ..paper_spring() }.validate().unwrap_err().field,
        "knee"
    );
    assert_eq!(
        BilinearSpring { free_length: f64::NAN, ..paper_spring() }.validate().unwrap_err().field,
        "free_length"
    );
    assert_eq!(
        AsymmetricDamper { rebound: 1.0, compression: -2.0 }.validate().unwrap_err().field,
        "compression"
    );
    assert_eq!(
        PointFollowerTire { radius: 0.0, ..paper_tire() }.validate().unwrap_err().field,
        "radius"
    );
    assert_eq!(
        HaversineBump { height: 0.1, length: -1.0, start: 0.0 }.validate().unwrap_err().field,
        "length"
    );
    assert_eq!(Gravity { acceleration: f64::INFINITY }.validate().unwrap_err().field, "gravity");
    assert!(paper_spring().validate().is_ok());
    assert!(paper_tire().validate().is_ok());
}

#[test]
fn serde_rejects_unknown_fields_and_round_trips() {
    let s: BilinearSpring = toml::from_str("stiffness = 1.0\nfree_length = 0.5\n").unwrap();
    assert_eq!(s.knee, None);
    assert_eq!(s.stiffness_ratio, 1.0);
    let e = toml::from_str::<BilinearSpring>(
        "stiffness = 1.0\nfree_length = 0.5\nstifness_ratio = 3\n",
    )
    .unwrap_err();
    assert!(e.to_string().contains("unknown field `stifness_ratio`"), "{e}");
    let back: BilinearSpring = toml::from_str(&toml::to_string(&paper_spring()).unwrap()).unwrap();
    assert_eq!(back, paper_spring());
    let back: PointFollowerTire = toml::from_str(&toml::to_string(&paper_tire()).unwrap()).unwrap();
    assert_eq!(back, paper_tire());
}

proptest! {
    /// On an even grid the segment comes from a division; it must be the
    /// one the binary search finds, wherever x falls (on a knot, between
    /// knots, at the rounding edge of a knot).
    #[test]
    fn an_even_table_finds_the_segment_a_search_finds(
        start in -50.0f64..50.0,
        spacing in 1e-3f64..2.0,
        n in 2usize..400,
        u in 0.0f64..1.0,
        knot in 0usize..400,
        nudge in -2i32..=2,
    ) {
        let points: Vec<[f64; 2]> =
            (0..n).map(|k| [start + k as f64 * spacing, (k as f64 * 0.37).sin()]).collect();
        let table = RoadTable::new(&points, Interpolation::Cubic).unwrap();
        let x_of = |k: usize| points[k][0];
        let span = x_of(n - 1) - x_of(0);
        // A point inside, a knot, and a knot moved by a few ulps.
        let knot = x_of(knot.min(n - 1));
        let ulps = f64::from_bits((knot.to_bits() as i64 + i64::from(nudge)) as u64);
        for x in [x_of(0) + u * span, knot, ulps] {
            if x <= x_of(0) || x >= x_of(n - 1) {
                continue;
            }
            let searched = points.partition_point(|p| p[0] <= x) - 1;
            prop_assert_eq!(table.segment(x), searched, "x = {}", x);
        }
    }
}
