//! Unit tests of the geometry internals: joint clamping and wedges, warm-start robustness, arcs close
//! to a full turn, the Bézier tables.

use super::*;
use std::f64::consts::PI;

fn line(length: f64) -> SegmentSpec {
    SegmentSpec::Line { length }
}

fn arc(radius: f64, angle: f64, bend: [f64; 3]) -> SegmentSpec {
    SegmentSpec::Arc {
        radius,
        angle,
        bend_direction: bend,
    }
}

/// The thesis' Bézier tube of §2.3.1 (Eq. 2.10) after a 0.05 m entry line.
pub(crate) fn thesis() -> Centerline {
    Centerline::new(&[
        line(0.05),
        SegmentSpec::Bezier {
            control_points: [
                [0.05, 0.0, 0.0],
                [0.65, 0.0, 0.0],
                [0.05, -0.4, 0.0],
                [0.65, -0.4, 0.0],
            ],
        },
    ])
    .unwrap()
}

#[test]
fn feet_within_1e_12_of_a_segment_end_are_clamped() {
    let cl = Centerline::new(&[line(0.1)]).unwrap();
    let p = V3::new(0.1 + 5e-13, 1e-3, 0.0);
    let pr = cl.project(&p, None).unwrap();
    assert_eq!(pr.s, 0.1);
    assert_eq!(pr.point, V3::new(0.1, 0.0, 0.0));
    assert!(cl.project(&V3::new(0.1 + 2e-12, 1e-3, 0.0), None).is_none());
    let pr = cl.project(&V3::new(-5e-13, 0.0, 1e-3), None).unwrap();
    assert_eq!(pr.s, 0.0);
    assert!(cl.project(&V3::new(-2e-12, 0.0, 1e-3), None).is_none());

    // arc end
    let cl = Centerline::new(&[arc(0.1, 1.0, [0.0, 1.0, 0.0])]).unwrap();
    let end = cl.exit_point();
    let p = end + cl.exit_tangent() * 5e-13 + V3::z() * 1e-3;
    let pr = cl.project(&p, None).unwrap();
    assert!((pr.s - cl.length()).abs() < 1e-15);
    assert_eq!(
        pr.hint,
        ProjectionHint {
            segment: 0,
            param: 1.0
        }
    );
}

#[test]
fn points_in_the_wedge_of_a_slightly_kinked_joint_project_onto_the_joint() {
    // P2 - P1 is 9e-7 rad off the incoming tangent (accepted: < 1e-6 rad), which opens a thin wedge
    // on the -Y side of the joint where neither segment has an interior foot.
    let eps: f64 = 9e-7;
    let p1 = [0.05, 0.0, 0.0];
    let p2 = [0.05 + 0.05 * eps.cos(), 0.05 * eps.sin(), 0.0];
    let cl = Centerline::new(&[
        line(0.05),
        SegmentSpec::Bezier {
            control_points: [p1, p2, [0.15, -0.05, 0.0], [0.2, -0.05, 0.0]],
        },
    ])
    .unwrap();
    let p = V3::new(0.05 + 1e-10, -1e-3, 0.0);
    // neither segment has an interior foot:
    assert!(matches!(cl.segs[0].foot(&p, None), Foot::Beyond));
    assert!(matches!(cl.segs[1].foot(&p, None), Foot::Absent));
    for hint in [None, Some(cl.hint_at(0.04)), Some(cl.hint_at(0.06))] {
        let pr = cl.project(&p, hint).expect("no gap at the joint");
        assert!((pr.s - 0.05).abs() < 1e-15);
        assert!((pr.distance - (p - V3::from(p1)).norm()).abs() < 1e-18);
    }
}

#[test]
fn warm_start_from_a_far_hint_falls_back_to_the_global_search() {
    let cl = thesis();
    let rmin = cl.min_radius_of_curvature();
    assert!(rmin > 0.1 && rmin < 0.12);
    for k in 1..40 {
        let s = cl.length() * k as f64 / 40.0;
        let t = cl.tangent(s);
        let n = t.cross(&V3::z());
        let p = cl.point(s) + n * 2e-3;
        let cold = cl.project(&p, None).unwrap();
        assert!((cold.s - s).abs() < 1e-10);
        for u in [0.0, 0.25, 0.5, 0.75, 1.0, f64::NAN] {
            let warm = cl
                .project(
                    &p,
                    Some(ProjectionHint {
                        segment: 1,
                        param: u,
                    }),
                )
                .unwrap();
            assert!(
                (warm.s - cold.s).abs() < 1e-12,
                "s = {s}, hint u = {u}: {} vs {}",
                warm.s,
                cold.s
            );
        }
        // out-of-range segment index and a line hint far away
        let warm = cl
            .project(
                &p,
                Some(ProjectionHint {
                    segment: 7,
                    param: 0.0,
                }),
            )
            .unwrap();
        assert!((warm.s - cold.s).abs() < 1e-12);
        let warm = cl
            .project(
                &p,
                Some(ProjectionHint {
                    segment: 0,
                    param: 0.0,
                }),
            )
            .unwrap();
        assert!((warm.s - cold.s).abs() < 1e-12);
    }
}

#[test]
fn arc_close_to_a_full_turn() {
    let angle = 2.0 * PI - 1e-3;
    let cl = Centerline::new(&[arc(0.1, angle, [0.0, 1.0, 0.0])]).unwrap();
    assert!((cl.length() - 0.1 * angle).abs() < 1e-15);
    for s in [1e-6, 0.1, 0.1 * (angle - 1e-4)] {
        let c = cl.point(s);
        let p = c + V3::z() * 1e-3;
        let pr = cl.project(&p, None).unwrap();
        assert!((pr.s - s).abs() < 1e-13, "{} vs {s}", pr.s);
    }
    // in the 1e-3 rad gap between the end and the start: no foot
    let centre = V3::new(0.0, 0.1, 0.0);
    let th: f64 = -0.5e-3; // angle measured from the start
    let p = centre + V3::new(th.sin(), -th.cos(), 0.0) * 0.1;
    assert!(cl.project(&p, None).is_none());
}

#[test]
fn bezier_tables_are_consistent() {
    let cl = thesis();
    let Kind::Bezier(b) = &cl.segs[1].kind else {
        panic!("not a bezier")
    };
    // nodes are strictly increasing and the arc length is monotone
    for w in b.nodes_u_for_tests().windows(2) {
        assert!(w[1] > w[0]);
    }
    // the frame at every node has the tangent as first column
    for (k, &u) in b.nodes_u_for_tests().iter().enumerate() {
        let f = b.frame(u);
        assert!((f.column(0) - b.tangent(u)).norm() < 1e-14, "node {k}");
    }
    // the frame is continuous across the end of the straight entry and identity there
    let f = cl.frame(0.05 + 1e-12);
    assert!((f - Matrix3::identity()).iter().all(|x| x.abs() < 1e-9));
}

#[test]
fn hint_at_round_trips_through_the_local_parameters() {
    let cl = Centerline::new(&[
        line(0.05),
        arc(0.1, 1.0, [0.0, 0.0, 1.0]),
        SegmentSpec::Bezier {
            control_points: {
                let tmp = Centerline::new(&[line(0.05), arc(0.1, 1.0, [0.0, 0.0, 1.0])]).unwrap();
                let e = tmp.exit_point();
                let t = tmp.exit_tangent();
                let q = |v: V3| [v.x, v.y, v.z];
                [
                    q(e),
                    q(e + t * 0.03),
                    q(e + t * 0.06 + V3::y() * 0.02),
                    q(e + t * 0.09 + V3::y() * 0.02),
                ]
            },
        },
    ])
    .unwrap();
    for k in 0..=30 {
        let s = cl.length() * k as f64 / 30.0;
        let h = cl.hint_at(s);
        let p = cl.point(s) + cl.frame(s).column(1) * 1e-3;
        let pr = cl.project(&p, Some(h)).unwrap();
        assert!((pr.s - s).abs() < 1e-12, "{} vs {s}", pr.s);
        if k > 0 && k < 30 {
            assert!(
                (pr.hint.param - h.param).abs() < 1e-9,
                "{:?} vs {:?}",
                pr.hint,
                h
            );
        }
    }
}

#[test]
fn reach_of_typical_chains() {
    // straight: unbounded
    assert_eq!(
        Centerline::new(&[line(0.3)]).unwrap().reach(),
        f64::INFINITY
    );
    // the thesis S-curve: its two horizontal parts are 0.4 m apart, so R_min decides
    let cl = thesis();
    assert_eq!(cl.reach(), cl.min_radius_of_curvature());
    // a hairpin whose straight legs are 0.02 m apart: limited by the bottleneck, not by R = 0.01
    let cl = Centerline::new(&[line(0.1), arc(0.01, PI, [0.0, 1.0, 0.0]), line(0.1)]).unwrap();
    let r = cl.reach();
    assert!(
        r > 0.45 * 0.02 * 0.98 && r <= 0.45 * 0.02 + 1e-12,
        "reach {r}"
    );
}

#[test]
fn a_hint_on_a_far_part_of_the_chain_does_not_stick() {
    // After a U-turn the last line runs back along -X at y = 0.1, over the region before the
    // entry. A point before the entry has its only interior foot on that far line; when the point
    // then moves into the entry line, the stale hint must not be accepted.
    let cl = Centerline::new(&[line(0.1), arc(0.05, PI, [0.0, 1.0, 0.0]), line(0.3)]).unwrap();
    assert!((cl.reach() - 0.045).abs() < 1e-3);
    let outside = V3::new(-0.1, 1e-3, 0.0);
    let far = cl.project(&outside, None).unwrap();
    assert_eq!(far.hint.segment, 2);
    assert!((far.distance - 0.099).abs() < 1e-12);
    let inside = V3::new(0.05, 1e-3, 0.0);
    let pr = cl.project(&inside, Some(far.hint)).unwrap();
    assert_eq!(pr.hint.segment, 0);
    assert!((pr.s - 0.05).abs() < 1e-15);
    assert!((pr.distance - 1e-3).abs() < 1e-15);
}

#[test]
fn a_point_beyond_the_exit_of_a_tube_that_bends_back_has_no_foot() {
    // A U-turn: entry line along +X to (0.1, 0, 0), a half turn of R = 0.05 m towards +Y, an exit
    // line back along −X to (0.05, 0.1, 0). A point 2 cm beyond the exit lies 0.1 m above a
    // perpendicular foot on the entry line, but the exit end is its nearest centerline point:
    // it is outside the tube (no foot), not 0.1 m deep in the entry line's wall.
    let cl = Centerline::new(&[line(0.1), arc(0.05, PI, [0.0, 1.0, 0.0]), line(0.05)]).unwrap();
    let exit = cl.exit_point();
    assert!((exit - V3::new(0.05, 0.1, 0.0)).norm() < 1e-15);
    let beyond = V3::new(0.03, 0.1, 2e-3);
    assert!(cl.project(&beyond, None).is_none());
    // and with a warm start on the exit line (the foot has left its end: the global search)
    let hint = cl.project(&V3::new(0.06, 0.1, 2e-3), None).unwrap().hint;
    assert!(cl.project(&beyond, Some(hint)).is_none());
    // the same point moved 1 cm back inside the exit has its foot on the exit line
    let inside = cl.project(&V3::new(0.06, 0.1, 2e-3), None).unwrap();
    assert_eq!(inside.hint.segment, 2);
    assert!((inside.distance - 2e-3).abs() < 1e-15);
    assert!((inside.s - (cl.length() - 0.01)).abs() < 1e-12);
}
