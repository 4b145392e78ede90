//! `model::urdf` against Pinocchio, and the URDF refusals.
//!
//! The oracle is `tests/fixtures/urdf/pinocchio_oracle.json`, written by
//! `tests/fixtures/urdf/pinocchio_oracle.py` from Pinocchio's CRBA, `nonLinearEffects`,
//! generalized gravity and frame placement on the same URDFs (example-robot-data's double
//! pendulum, Panda and the left leg of its human model), 8 random states each.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use exo_core::model::{JointFrame, SerialArm, UrdfChain};
use nalgebra::{SMatrix, SVector};

fn fixtures() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures/urdf")
}

fn oracle() -> serde_json::Value {
    let text = std::fs::read_to_string(fixtures().join("pinocchio_oracle.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn numbers(v: &serde_json::Value) -> Vec<f64> {
    match v {
        serde_json::Value::Array(items) => items.iter().flat_map(numbers).collect(),
        other => vec![other.as_f64().unwrap()],
    }
}

fn chain(name: &str) -> (UrdfChain, serde_json::Value) {
    let all = oracle();
    let case = all[name].clone();
    let file = case["file"].as_str().unwrap();
    let text = std::fs::read_to_string(fixtures().join(file)).unwrap();
    let c = UrdfChain::parse(
        &text,
        case["base"].as_str().unwrap(),
        case["tip"].as_str().unwrap(),
    )
    .unwrap();
    (c, case)
}

/// `|a - b| <= 1e-10 max(1, |b|_inf)`, element by element.
fn assert_close(what: &str, a: &[f64], b: &[f64]) {
    assert_eq!(a.len(), b.len(), "{what}");
    let scale = b.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= 1e-10 * scale,
            "{what}[{i}]: {x} vs Pinocchio {y}"
        );
    }
}

fn compare<const N: usize>(name: &str) {
    let (c, case) = chain(name);
    let names: Vec<String> = joint_names(&case["joints"]);
    assert_eq!(c.joint_names, names, "{name}: the chain's joints");
    let arm: SerialArm<N> = c.arm().unwrap();
    for s in case["states"].as_array().unwrap() {
        let q = SVector::<f64, N>::from_vec(numbers(&s["q"]));
        let qd = SVector::<f64, N>::from_vec(numbers(&s["qd"]));
        // Pinocchio's matrices are row-major nested lists; M is symmetric.
        let m = SMatrix::<f64, N, N>::from_row_slice(&numbers(&s["mass_matrix"]));
        assert_close(
            &format!("{name} M"),
            arm.mass_matrix(&q).as_slice(),
            m.as_slice(),
        );
        assert_close(
            &format!("{name} C qd + g"),
            arm.bias(&q, &qd).as_slice(),
            &numbers(&s["nonlinear"]),
        );
        assert_close(
            &format!("{name} g"),
            arm.gravity(&q).as_slice(),
            &numbers(&s["gravity"]),
        );
        let (p, r) = arm.forward_kinematics(&q);
        assert_close(
            &format!("{name} tip position"),
            p.as_slice(),
            &numbers(&s["tip_position"]),
        );
        let r_oracle = nalgebra::Matrix3::from_row_slice(&numbers(&s["tip_rotation"]));
        assert_close(
            &format!("{name} tip rotation"),
            r.as_slice(),
            r_oracle.as_slice(),
        );
    }
}

fn joint_names(v: &serde_json::Value) -> Vec<String> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap().to_string())
        .collect()
}

#[test]
fn double_pendulum_matches_pinocchio() {
    compare::<2>("double_pendulum");
}

#[test]
fn panda_with_its_hand_folded_in_matches_pinocchio() {
    compare::<7>("panda");
}

#[test]
fn left_leg_of_the_human_model_matches_pinocchio() {
    compare::<6>("human_left_leg");
}

#[test]
fn limits_are_read_as_given() {
    let (c, _) = chain("human_left_leg");
    let hip_x = c.limits[1];
    assert_eq!(hip_x.position, (-1.047196667, 1.570795));
    assert_eq!((hip_x.velocity, hip_x.effort), (12.0, 120.0));
    assert!(c
        .links
        .iter()
        .all(|l| matches!(l.joint, JointFrame::Placed { .. })));
}

#[test]
fn what_hangs_off_the_last_body_is_folded_into_it() {
    // panda_link7 (0.735522 kg) + link8 (0) + the hand (0.73) + two fingers (0.015 each).
    let (c, _) = chain("panda");
    let last = c.links.last().unwrap();
    assert!(
        (last.mass - (0.735522 + 0.73 + 0.015 + 0.015)).abs() < 1e-12,
        "{}",
        last.mass
    );
    assert!((c.tool - nalgebra::Vector3::new(0.0, 0.0, 0.107)).norm() < 1e-15);
}

fn refusal(urdf: &str, base: &str, tip: &str) -> exo_core::model::UrdfError {
    UrdfChain::parse(urdf, base, tip).unwrap_err()
}

fn fixture(file: &str) -> String {
    std::fs::read_to_string(fixtures().join(file)).unwrap()
}

/// A two-link URDF with `inertia` on the second link and `extra` inserted before the end.
fn two_links(inertia: &str, extra: &str) -> String {
    format!(
        r#"<robot name="t">
  <link name="base"/>
  <link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="b"><inertial><origin xyz="0.1 0 0"/><mass value="1"/><inertia {inertia}/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <joint name="j2" type="revolute"><origin xyz="0.3 0 0"/><parent link="a"/><child link="b"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  {extra}
</robot>"#
    )
}

const UNIT: &str = r#"ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1""#;

#[test]
fn bad_urdfs_are_refused_naming_what_is_wrong() {
    let panda = fixture("panda.urdf");
    let e = refusal(&panda, "panda_link0", "panda_leftfinger");
    assert_eq!(e.argument, "urdf");
    assert!(
        e.reason.contains("'panda_finger_joint1'") && e.reason.contains("Prismatic"),
        "{e}"
    );
    let e = refusal(&panda, "panda_link0", "no_such_link");
    assert_eq!(e.argument, "tip");
    assert!(e.reason.contains("'no_such_link'"), "{e}");
    let e = refusal(&panda, "panda_link5", "panda_link2");
    assert_eq!(e.argument, "base");
    let human = fixture("human.urdf");
    let e = refusal(&human, "middle_pelvis", "left_hand");
    assert_eq!(e.argument, "tip");
    assert!(e.reason.contains("more than 7"), "{e}");
    let e = refusal("<robot", "a", "b");
    assert_eq!(e.argument, "urdf");
    // A link with two parents (a closed loop).
    let looped = two_links(
        UNIT,
        r#"<joint name="j3" type="fixed"><parent link="base"/><child link="b"/></joint>"#,
    );
    let e = refusal(&looped, "base", "b");
    assert!(e.reason.contains("two parent joints"), "{e}");
    // An inertia tensor with a negative eigenvalue.
    let bad = two_links(r#"ixx="1" ixy="2" ixz="0" iyy="1" iyz="0" izz="1""#, "");
    let e = refusal(&bad, "base", "b");
    assert!(
        e.reason.contains("'b'") && e.reason.contains("positive semi-definite"),
        "{e}"
    );
    // A massless, inertia-free last body: M is singular, and the joint is named.
    let empty = two_links(r#"ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0""#, "").replace(
        r#"<mass value="1"/><inertia ixx="0""#,
        r#"<mass value="0"/><inertia ixx="0""#,
    );
    let chain = UrdfChain::parse(&empty, "base", "b").unwrap();
    let e = chain.arm::<2>().unwrap_err();
    assert!(
        e.reason.contains("'j2'") && e.reason.contains("singular"),
        "{e}"
    );
    // The wrong joint count for the arm asked for.
    let ok = UrdfChain::parse(&two_links(UNIT, ""), "base", "b").unwrap();
    assert!(ok.arm::<3>().unwrap_err().reason.contains("has 2 joints"));
    assert!(ok.arm::<2>().is_ok());
}

/// Joint limits: a URDF's numbers as the arm applies them (the double pendulum's all-zero
/// limits mean none, the Panda's are kept) and their checks.
#[test]
fn joint_limits_from_urdfs_and_their_report() {
    use exo_core::model::JointLimits;
    let pendulum =
        UrdfChain::parse(&fixture("double_pendulum.urdf"), "base_link", "link2").unwrap();
    let arm = pendulum.arm::<2>().unwrap();
    assert!(arm.limits().iter().all(|l| *l == JointLimits::NONE));
    let panda = UrdfChain::parse(&fixture("panda.urdf"), "panda_link0", "panda_link7").unwrap();
    let arm = panda.arm::<7>().unwrap();
    assert_eq!(arm.limits()[0].position, (-2.8973, 2.8973));
    assert_eq!(arm.limits()[0].effort, 87.0);
    assert_eq!(arm.limits()[6].velocity, 2.61);
    // Scaling keeps the limits.
    assert_eq!(arm.scaled(0.8).unwrap().limits(), arm.limits());
    for (bad, name) in [
        (
            JointLimits {
                position: (1.0, -1.0),
                ..JointLimits::NONE
            },
            "limits.position",
        ),
        (
            JointLimits {
                velocity: 0.0,
                ..JointLimits::NONE
            },
            "limits.velocity",
        ),
        (
            JointLimits {
                effort: f64::NAN,
                ..JointLimits::NONE
            },
            "limits.effort",
        ),
    ] {
        let err = arm.with_limits([bad; 7]).unwrap_err().to_string();
        assert!(err.contains(name), "{err}");
    }
}
