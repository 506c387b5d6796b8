//! URDF loading: against DH models built independently, and the errors it reports.
#![cfg(feature = "urdf")]

use nalgebra::{Matrix3, Rotation3, Vector3};
use proptest::prelude::*;
use robodyn::chain::{JointType, SerialChain};
use robodyn::models::{puma560, twolink};
use robodyn::spatial::{Inertia, Transform};
use robodyn::urdf::{chain_from_urdf, urdf_dof};
use robodyn::{Manipulator, RobodynError, Vector};

thread_local! {
    /// The smallest |cos(pitch)| of the origins written since the last [`take_conditioning`]:
    /// rpy angles near gimbal lock (pitch ±π/2) carry rounding ~ε / |cos(pitch)|.
    static MIN_COS_PITCH: std::cell::Cell<f64> = const { std::cell::Cell::new(1.0) };
}

fn origin(t: &Transform) -> String {
    let (r, p, y) = Rotation3::from_matrix_unchecked(t.e).euler_angles();
    MIN_COS_PITCH.with(|c| c.set(c.get().min(p.cos().abs())));
    format!(r#"<origin xyz="{} {} {}" rpy="{r} {p} {y}"/>"#, t.r.x, t.r.y, t.r.z)
}

/// How much the written rpy angles amplify rounding (1 away from gimbal lock), and reset.
fn take_conditioning() -> f64 {
    MIN_COS_PITCH.with(|c| 1.0 / c.replace(1.0).max(1e-6))
}

fn inertial(i: &Inertia) -> String {
    let (c, ic) = (i.com(), i.inertia_about_com());
    format!(
        r#"<inertial><origin xyz="{} {} {}" rpy="0 0 0"/><mass value="{}"/><inertia ixx="{}" ixy="{}" ixz="{}" iyy="{}" iyz="{}" izz="{}"/></inertial>"#,
        c.x,
        c.y,
        c.z,
        i.m,
        ic[(0, 0)],
        ic[(0, 1)],
        ic[(0, 2)],
        ic[(1, 1)],
        ic[(1, 2)],
        ic[(2, 2)]
    )
}

fn rot(angles: [f64; 3]) -> Transform {
    Transform { e: *Rotation3::from_euler_angles(angles[0], angles[1], angles[2]).matrix(), r: Vector3::zeros() }
}

/// Writes a chain as URDF with each link frame rotated by `twist[j]` (so joint axes are not
/// z), a massless flange link behind a fixed joint after joint 3, link 2's inertia split
/// between link 2 and a fixed child, and a fixed tool link at the DH end frame.
fn to_urdf<const N: usize>(chain: &SerialChain<N>, twist: &[[f64; 3]]) -> String {
    let mut xml = String::from(r#"<robot name="generated"><link name="base"/>"#);
    let mut parent = "base".to_owned();
    let mut parent_q = Transform::identity();
    for (j, b) in chain.bodies().iter().enumerate() {
        let q = rot(twist[j]);
        // Child frame = body frame · Q; origin = Q_parentᵀ · pre · Tz(d) · Q.
        let tz = Transform { e: Matrix3::identity(), r: Vector3::new(0.0, 0.0, b.fixed) };
        let o = parent_q.inverse().compose(&b.pre).compose(&tz).compose(&q);
        let axis = q.e.transpose() * Vector3::z();
        let name = format!("link{}", j + 1);
        let kind = if b.joint == JointType::Revolute { "revolute" } else { "prismatic" };
        let inertia = b.inertia.to_parent(&q.inverse());
        let (own, split) = if j == 1 {
            let piece = Inertia::from_com(
                2.0,
                &Vector3::new(0.1, -0.05, 0.2),
                &Matrix3::from_diagonal(&Vector3::new(0.01, 0.02, 0.03)),
            );
            (Inertia { m: inertia.m - piece.m, h: inertia.h - piece.h, io: inertia.io - piece.io }, Some(piece))
        } else {
            (inertia, None)
        };
        xml += &format!(
            r#"<joint name="j{}" type="{kind}"><parent link="{parent}"/><child link="{name}"/>{}<axis xyz="{} {} {}"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint><link name="{name}">{}</link>"#,
            j + 1,
            origin(&o),
            axis.x,
            axis.y,
            axis.z,
            inertial(&own)
        );
        parent = name.clone();
        if let Some(piece) = split {
            // The piece lives in a fixed child frame offset and rotated from link 2.
            let f = Transform {
                e: *Rotation3::from_euler_angles(0.3, -0.2, 0.9).matrix(),
                r: Vector3::new(0.05, 0.02, -0.1),
            };
            xml += &format!(
                r#"<joint name="j2_fixed" type="fixed"><parent link="{name}"/><child link="link2b"/>{}</joint><link name="link2b">{}</link>"#,
                origin(&f),
                inertial(&piece.to_parent(&f.inverse()))
            );
        }
        parent_q = q;
        if j == 2 {
            let flange =
                Transform { e: *Rotation3::from_euler_angles(0.5, 0.1, -0.4).matrix(), r: Vector3::new(0.0, 0.1, 0.0) };
            xml += &format!(
                r#"<joint name="flange" type="fixed"><parent link="{name}"/><child link="flange"/>{}</joint><link name="flange"/>"#,
                origin(&flange)
            );
            parent = "flange".into();
            parent_q = q.compose(&flange);
        }
    }
    let last = &chain.bodies()[N - 1];
    let tool = parent_q.inverse().compose(&last.distal);
    xml += &format!(
        r#"<joint name="tool" type="fixed"><parent link="{parent}"/><child link="tool"/>{}</joint><link name="tool"/></robot>"#,
        origin(&tool)
    );
    xml
}

fn vec6() -> impl Strategy<Value = Vector<6>> {
    prop::array::uniform6(-2.5f64..2.5).prop_map(Vector::<6>::from)
}

proptest! {
    /// The PUMA 560 written as URDF with twisted frames, fixed joints and split inertias has
    /// the dynamics and kinematics of the DH model.
    #[test]
    fn urdf_puma_equals_dh_puma(q in vec6(), qd in vec6(), qdd in vec6(), twist in prop::collection::vec(prop::array::uniform3(-3.0f64..3.0), 6)) {
        let dh = puma560::rtb_6dof().unwrap().rigid();
        let xml = to_urdf(&dh, &twist);
        // Tolerances relative to the quantities' size and to the conditioning κ of the URDF's
        // rpy angles: a frame pitched near ±π/2 (gimbal lock) is written with ~ε κ of rounding,
        // κ = 1 / |cos(pitch)| (a twist of −1.57089 rad, κ = 1e4, gave 2.3e-11 N·m on 17 N·m
        // of gravity and failed an absolute 1e-11).
        let kappa = take_conditioning();
        prop_assert_eq!(urdf_dof(&xml).unwrap(), 6);
        let urdf = chain_from_urdf::<6>(&xml).unwrap();
        let close = |a: f64, scale: f64, tol: f64| a < tol * kappa * (1.0 + scale);
        let m = dh.mass_matrix(&q);
        prop_assert!(close((urdf.mass_matrix(&q) - m).abs().max(), m.abs().max(), 1e-13));
        let c = dh.coriolis_matrix(&q, &qd);
        prop_assert!(close((urdf.coriolis_matrix(&q, &qd) - c).abs().max(), c.abs().max(), 1e-13));
        let (g, tau) = (dh.gravity(&q), dh.inverse_dynamics(&q, &qd, &qdd));
        let g_err = (urdf.gravity(&q) - g).abs().max();
        prop_assert!(close(g_err, g.abs().max(), 1e-13), "gravity error {g_err:e} (κ = {kappa:e})");
        prop_assert!(close((urdf.inverse_dynamics(&q, &qd, &qdd) - tau).abs().max(), tau.abs().max(), 1e-12));
        let (a, b) = (urdf.end_frame(&q), dh.end_frame(&q));
        prop_assert!(close((a.e - b.e).abs().max(), 0.0, 1e-12) && close((a.r - b.r).norm(), b.r.norm(), 1e-12), "{} {} vs {} {}", a.e, a.r, b.e, b.r);
    }
}

#[test]
fn urdf_two_link_equals_closed_form_model() {
    let xml = r#"<robot name="rr">
      <link name="base"/>
      <joint name="shoulder" type="continuous"><parent link="base"/><child link="upper"/><axis xyz="0 0 1"/></joint>
      <link name="upper"><inertial><origin xyz="0.5 0 0"/><mass value="2.0"/>
        <inertia ixx="0" ixy="0" ixz="0" iyy="0.16666666666666666" iyz="0" izz="0.16666666666666666"/></inertial></link>
      <joint name="elbow" type="revolute"><parent link="upper"/><child link="fore"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/>
        <limit lower="-3" upper="3" effort="10" velocity="5"/><dynamics damping="0.0" friction="0.0"/></joint>
      <link name="fore"><inertial><origin xyz="0.4 0 0"/><mass value="1.5"/>
        <inertia ixx="0" ixy="0" ixz="0" iyy="0.08" iyz="0" izz="0.08"/></inertial></link>
    </robot>"#;
    let urdf = chain_from_urdf::<2>(xml).unwrap().with_gravity([0.0, -9.81, 0.0]).unwrap();
    let rods = twolink::planar_rods().unwrap();
    for (q, qd) in [([0.3, -1.2], [0.7, -0.4]), ([2.0, 0.4], [-1.5, 2.2])] {
        let (q, qd) = (Vector::<2>::from(q), Vector::<2>::from(qd));
        assert!((urdf.mass_matrix(&q) - rods.mass_matrix(&q)).abs().max() < 1e-13);
        assert!((urdf.coriolis_matrix(&q, &qd) - rods.coriolis_matrix(&q, &qd)).abs().max() < 1e-13);
        assert!((urdf.gravity(&q) - rods.gravity(&q)).abs().max() < 1e-12);
    }
    assert_eq!(urdf.bodies()[1].limits, Some((-3.0, 3.0)));
    assert_eq!(urdf.bodies()[0].limits, None, "continuous joints have no limits");
}

fn reason(e: RobodynError) -> String {
    match e {
        RobodynError::InvalidModel { reason, .. } => reason,
        other => panic!("expected InvalidModel, got {other}"),
    }
}

#[test]
fn errors_say_what_and_where() {
    let err = chain_from_urdf::<1>("<robot name='x'><link name='a'>").unwrap_err();
    assert!(reason(err).starts_with("malformed URDF"));

    let branch = r#"<robot name="tree"><link name="a"/><link name="b"/><link name="c"/>
      <joint name="ab" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      <joint name="ac" type="revolute"><parent link="a"/><child link="c"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#;
    let r = reason(chain_from_urdf::<2>(branch).unwrap_err());
    assert!(r.contains("link `a`") && r.contains("ab") && r.contains("ac"), "{r}");

    let planar = r#"<robot name="p"><link name="a"/><link name="b"/>
      <joint name="slide" type="planar"><parent link="a"/><child link="b"/></joint></robot>"#;
    assert!(reason(chain_from_urdf::<1>(planar).unwrap_err()).contains("joint `slide`"));

    let one = r#"<robot name="one"><link name="a"/><link name="b"/>
      <joint name="j" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/></joint></robot>"#;
    assert!(matches!(chain_from_urdf::<2>(one), Err(RobodynError::DimensionMismatch { expected: 2, got: 1, .. })));
    assert!(chain_from_urdf::<1>(one).is_ok());

    let cycle = r#"<robot name="c"><link name="r"/><link name="a"/><link name="b"/>
      <joint name="ra" type="continuous"><parent link="r"/><child link="a"/><axis xyz="0 0 1"/></joint>
      <joint name="ab" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
      <joint name="ba" type="continuous"><parent link="b"/><child link="a"/><axis xyz="0 0 1"/></joint></robot>"#;
    assert!(chain_from_urdf::<2>(cycle).is_err());

    // A fixed side branch (a sensor) is merged, not an error.
    let sensor = r#"<robot name="s"><link name="a"/><link name="b"/><link name="cam"><inertial><mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link><link name="c"/>
      <joint name="j1" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
      <joint name="mount" type="fixed"><parent link="b"/><child link="cam"/><origin xyz="0.2 0 0"/></joint>
      <joint name="j2" type="continuous"><parent link="b"/><child link="c"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/></joint></robot>"#;
    let chain = chain_from_urdf::<2>(sensor).unwrap();
    // The camera's 0.5 kg at 0.2 m on link 1: M11 gains 0.5·0.2² + 0.001 at any q.
    assert!((chain.mass_matrix(&Vector::<2>::zeros())[(0, 0)] - (0.5 * 0.04 + 0.001)).abs() < 1e-12);

    let orphan = r#"<robot name="o"><link name="a"/><link name="b"/><link name="z"/>
      <joint name="j" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/></joint></robot>"#;
    assert!(reason(chain_from_urdf::<1>(orphan).unwrap_err()).contains("root links"));
}

/// A two-joint arm with one attribute replaced, for the non-finite checks.
fn arm_with(origin: &str, mass: &str, damping: &str) -> String {
    format!(
        r#"<robot name="nf"><link name="a"/><link name="b"><inertial><mass value="{mass}"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link><link name="c"/>
      <joint name="j1" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><dynamics damping="{damping}" friction="0"/></joint>
      <joint name="j2" type="continuous"><parent link="b"/><child link="c"/><origin xyz="{origin}"/><axis xyz="0 0 1"/></joint></robot>"#
    )
}

#[test]
fn non_finite_values_are_rejected_by_name() {
    assert!(chain_from_urdf::<2>(&arm_with("1 0 0", "1", "0.1")).is_ok());
    for (xml, needle) in [
        (arm_with("NaN 0 0", "1", "0.1"), "joint `j2`: non-finite origin"),
        (arm_with("1 inf 0", "1", "0.1"), "joint `j2`: non-finite origin"),
        (arm_with("1 0 0", "NaN", "0.1"), "link `b`: non-finite inertial"),
        (arm_with("1 0 0", "-2", "0.1"), "link `b`: negative mass"),
        (arm_with("1 0 0", "1", "inf"), "joint `j1`: dynamics"),
        (arm_with("1 0 0", "1", "-1"), "joint `j1`: dynamics"),
    ] {
        let r = reason(chain_from_urdf::<2>(&xml).unwrap_err());
        assert!(r.contains(needle), "{needle}: {r}");
    }
}

/// Loading is linear in the description: 10 000 fixed joints hanging off a two-joint arm
/// (the quadratic walk this replaced took over a minute) load, and their masses are merged.
#[test]
fn long_fixed_tails_load_and_merge() {
    let n = 10_000;
    let mut xml = String::from(
        r#"<robot name="tail"><link name="a"/><link name="b"/><link name="c"/>
      <joint name="j1" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
      <joint name="j2" type="continuous"><parent link="b"/><child link="c"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/></joint>"#,
    );
    let mut parent = "c".to_owned();
    for k in 0..n {
        let link = format!("t{k}");
        xml.push_str(&format!(
            r#"<link name="{link}"><inertial><mass value="0.001"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
            <joint name="f{k}" type="fixed"><parent link="{parent}"/><child link="{link}"/></joint>"#
        ));
        parent = link;
    }
    xml.push_str("</robot>");
    let chain = chain_from_urdf::<2>(&xml).unwrap();
    // 10 kg of point masses at the origin of link 2, 1 m from axis 1: M22 = 0, M11 = 10.
    let m = chain.mass_matrix(&Vector::<2>::zeros());
    assert!((m[(0, 0)] - 10.0).abs() < 1e-9, "{m}");

    let too_many = format!(
        "<robot name='big'>{}</robot>",
        (0..=robodyn::urdf::MAX_LINKS).map(|k| format!("<link name='l{k}'/>")).collect::<String>()
    );
    assert!(reason(chain_from_urdf::<1>(&too_many).unwrap_err()).contains("at most"));
}

/// Deeply nested XML is a typed error, not a stack overflow of the XML parser (found by
/// `cargo xtask stress`: 20 000 levels aborted the process); comments and quoted `>` do not
/// count as nesting.
#[test]
fn deep_nesting_is_rejected_before_parsing() {
    let inner = r#"<robot name="r"><link name="base"/></robot>"#;
    let deep = format!("{}{inner}{}", "<a>".repeat(20_000), "</a>".repeat(20_000));
    match robodyn::urdf::urdf_dof(&deep) {
        Err(robodyn::RobodynError::InvalidModel { reason, .. }) => assert!(reason.contains("nested"), "{reason}"),
        other => panic!("expected a nesting error, got {other:?}"),
    }
    let commented =
        format!(r#"<!-- {} --><robot name="r" note="a > b"><link name="base"/></robot>"#, "<x>".repeat(1000));
    assert_eq!(robodyn::urdf::urdf_dof(&commented).unwrap(), 0);
}
