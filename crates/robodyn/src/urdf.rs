//! Serial chains from URDF robot descriptions (feature `urdf`).
//!
//! Revolute, continuous and prismatic joints become joints of the chain; fixed joints are
//! merged into their parent body (their links' inertia added to it, their transforms folded
//! into the next joint). The description must be a single chain from its root link: a link
//! with two child joints, or floating, planar or spherical joints, are rejected with an error
//! that names the link or joint.

use std::collections::{HashMap, HashSet};

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};

use crate::chain::{Body, JointType, SerialChain};
use crate::error::{Result, RobodynError};
use crate::spatial::{Inertia, Transform};

fn invalid(model: &str, reason: String) -> RobodynError {
    RobodynError::InvalidModel { model: model.to_owned(), reason }
}

fn pose(p: &urdf_rs::Pose) -> Transform {
    let [r, pi, y] = p.rpy.0;
    Transform { e: *Rotation3::from_euler_angles(r, pi, y).matrix(), r: Vector3::from(p.xyz.0) }
}

fn rotation(e: Matrix3<f64>) -> Transform {
    Transform { e, r: Vector3::zeros() }
}

/// A rotation taking `e_z` to the unit vector `axis`.
fn z_to(axis: &Vector3<f64>) -> Matrix3<f64> {
    let z = Vector3::z();
    let k = z.cross(axis);
    if k.norm() < 1e-12 {
        return if axis.z > 0.0 {
            Matrix3::identity()
        } else {
            *Rotation3::from_axis_angle(&Vector3::x_axis(), core::f64::consts::PI).matrix()
        };
    }
    let angle = z.dot(axis).clamp(-1.0, 1.0).acos();
    *Rotation3::from_axis_angle(&Unit::new_normalize(k), angle).matrix()
}

/// A link's inertia in its own frame.
fn link_inertia(link: &urdf_rs::Link) -> Inertia {
    let i = &link.inertial;
    let t = pose(&i.origin);
    let m = i.inertia.clone();
    let local = Matrix3::new(m.ixx, m.ixy, m.ixz, m.ixy, m.iyy, m.iyz, m.ixz, m.iyz, m.izz);
    Inertia::from_com(i.mass.value, &Vector3::zeros(), &local).to_parent(&t)
}

/// The number of movable joints (revolute, continuous, prismatic) in a URDF description.
///
/// # Errors
/// As [`chain_from_urdf`].
pub fn urdf_dof(xml: &str) -> Result<usize> {
    let robot = parse(xml)?;
    Ok(walk(&robot)?.path.iter().filter(|step| movable(&step.joint)).count())
}

fn parse(xml: &str) -> Result<urdf_rs::Robot> {
    // Bounded before the XML parser allocates anything for the elements.
    for tag in ["<link", "<joint"] {
        let count = xml.matches(tag).count();
        if count > MAX_LINKS {
            return Err(invalid(
                "urdf",
                format!("{count} `{tag}` elements: at most {MAX_LINKS} links and {MAX_LINKS} joints are supported"),
            ));
        }
    }
    let depth = nesting_depth(xml);
    if depth > MAX_DEPTH {
        return Err(invalid("urdf", format!("elements nested {depth} deep: at most {MAX_DEPTH} levels are supported")));
    }
    urdf_rs::read_from_string(xml).map_err(|e| invalid("urdf", format!("malformed URDF: {e}")))
}

/// Deepest element nesting of an XML text (comments, CDATA, processing instructions and
/// quoted attribute values skipped), found in one pass before the recursive XML parser sees
/// the text: 20 000 nested elements overflowed its stack (found by `cargo xtask stress`).
fn nesting_depth(xml: &str) -> usize {
    let b = xml.as_bytes();
    let (mut i, mut depth, mut deepest) = (0usize, 0usize, 0usize);
    let skip_to = |from: usize, end: &[u8]| {
        b[from..].windows(end.len()).position(|w| w == end).map_or(b.len(), |p| from + p + end.len())
    };
    while i < b.len() {
        if b[i] != b'<' {
            i += 1;
            continue;
        }
        let rest = &b[i..];
        if rest.starts_with(b"<!--") {
            i = skip_to(i + 4, b"-->");
        } else if rest.starts_with(b"<![CDATA[") {
            i = skip_to(i + 9, b"]]>");
        } else if rest.starts_with(b"<?") || rest.starts_with(b"<!") {
            i = skip_to(i + 2, b">");
        } else if rest.starts_with(b"</") {
            depth = depth.saturating_sub(1);
            i = skip_to(i + 2, b">");
        } else {
            // An opening tag: find its end outside quotes; `/>` closes it at once.
            let mut j = i + 1;
            let mut quote = None;
            while j < b.len() {
                match (quote, b[j]) {
                    (None, q @ (b'"' | b'\'')) => quote = Some(q),
                    (Some(q), c) if c == q => quote = None,
                    (None, b'>') => break,
                    _ => {}
                }
                j += 1;
            }
            if j >= b.len() || b[j - 1] != b'/' {
                depth += 1;
                deepest = deepest.max(depth);
            }
            i = j + 1;
        }
    }
    deepest
}

/// Deepest element nesting accepted in a URDF text (a URDF needs about 5 levels).
pub const MAX_DEPTH: usize = 256;

fn movable(j: &urdf_rs::Joint) -> bool {
    matches!(
        j.joint_type,
        urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous | urdf_rs::JointType::Prismatic
    )
}

/// One joint of the main chain, with the fixed side branches hanging from its child link:
/// `(pose in the child link frame, link name)`.
struct Step {
    joint: urdf_rs::Joint,
    attached: Vec<(Transform, String)>,
}

/// The chain from the root link: the main path of joints, and the fixed side branches of the
/// root (which do not move and are ignored).
struct Walk {
    path: Vec<Step>,
}

/// Largest number of links (and joints) of a URDF description.
pub const MAX_LINKS: usize = 100_000;

/// The joint tree, indexed once: every query below is linear in the size of the description.
struct Tree<'a> {
    name: &'a str,
    children: HashMap<&'a str, Vec<&'a urdf_rs::Joint>>,
    /// Whether the subtree below a link contains a movable joint.
    moves_below: HashMap<&'a str, bool>,
}

impl<'a> Tree<'a> {
    fn kids(&self, link: &str) -> &[&'a urdf_rs::Joint] {
        self.children.get(link).map(Vec::as_slice).unwrap_or_default()
    }

    /// Whether the subtree below joint `j` (the joint included) contains a movable joint.
    fn moves(&self, j: &urdf_rs::Joint) -> bool {
        movable(j) || self.moves_below.get(j.child.link.as_str()).copied().unwrap_or(false)
    }

    /// Every link of the fixed subtree below `j`, with its pose in `base`'s frame.
    fn fixed_links(&self, j: &urdf_rs::Joint, base: Transform, out: &mut Vec<(Transform, String)>) {
        let mut stack = vec![(j, base)];
        while let Some((j, base)) = stack.pop() {
            let t = base.compose(&pose(&j.origin));
            out.push((t, j.child.link.clone()));
            stack.extend(self.kids(&j.child.link).iter().map(|k| (*k, t)));
        }
    }
}

fn check_joint(model: &str, j: &urdf_rs::Joint) -> Result<()> {
    if !movable(j) && j.joint_type != urdf_rs::JointType::Fixed {
        return Err(invalid(
            model,
            format!(
                "joint `{}`: type {:?} is not supported (revolute, continuous, prismatic, fixed)",
                j.name, j.joint_type
            ),
        ));
    }
    if j.mimic.is_some() {
        return Err(invalid(model, format!("joint `{}`: mimic joints are not supported", j.name)));
    }
    let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    if !finite(&j.origin.xyz.0) || !finite(&j.origin.rpy.0) {
        return Err(invalid(model, format!("joint `{}`: non-finite origin", j.name)));
    }
    if movable(j) && !finite(&[j.limit.lower, j.limit.upper]) {
        return Err(invalid(model, format!("joint `{}`: non-finite limit", j.name)));
    }
    if let Some(d) = &j.dynamics
        && !(d.damping.is_finite() && d.damping >= 0.0 && d.friction.is_finite() && d.friction >= 0.0)
    {
        return Err(invalid(
            model,
            format!(
                "joint `{}`: dynamics damping {} and friction {} must be finite and >= 0",
                j.name, d.damping, d.friction
            ),
        ));
    }
    Ok(())
}

fn check_link(model: &str, l: &urdf_rs::Link) -> Result<()> {
    let i = &l.inertial;
    let values =
        [i.mass.value, i.inertia.ixx, i.inertia.ixy, i.inertia.ixz, i.inertia.iyy, i.inertia.iyz, i.inertia.izz];
    let origin = i.origin.xyz.0.iter().chain(&i.origin.rpy.0);
    if values.iter().chain(origin).any(|v| !v.is_finite()) {
        return Err(invalid(model, format!("link `{}`: non-finite inertial parameter", l.name)));
    }
    if i.mass.value < 0.0 {
        return Err(invalid(model, format!("link `{}`: negative mass {}", l.name, i.mass.value)));
    }
    Ok(())
}

/// Follows the chain from the root; errors for anything that is not a serial chain.
fn walk(robot: &urdf_rs::Robot) -> Result<Walk> {
    let name = if robot.name.is_empty() { "urdf" } else { robot.name.as_str() };
    if robot.links.len() > MAX_LINKS || robot.joints.len() > MAX_LINKS {
        return Err(invalid(
            name,
            format!(
                "{} links and {} joints: at most {MAX_LINKS} of each are supported",
                robot.links.len(),
                robot.joints.len()
            ),
        ));
    }
    for l in &robot.links {
        check_link(name, l)?;
    }
    let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
    for j in &robot.joints {
        check_joint(name, j)?;
        children.entry(j.parent.link.as_str()).or_default().push(j);
    }
    let child_links: HashSet<&str> = robot.joints.iter().map(|j| j.child.link.as_str()).collect();
    let roots: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).filter(|l| !child_links.contains(l)).collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] => return Err(invalid(name, "no root link (every link is some joint's child)".into())),
        many => {
            return Err(invalid(name, format!("not a single tree: root links {}", many.join(", "))));
        }
    };
    let moves_below = movable_subtrees(name, root, &children)?;
    let tree = Tree { name, children, moves_below };
    let mut path: Vec<Step> = Vec::new();
    let mut at = root.to_owned();
    loop {
        let kids = tree.kids(&at);
        let mut onward = Vec::new();
        let mut attached = Vec::new();
        for j in kids {
            if tree.moves(j) || kids.len() == 1 {
                // A lone fixed joint (a flange, a tool) continues the chain: the last link of
                // such a path is the tool frame.
                onward.push(*j);
            } else {
                tree.fixed_links(j, Transform::identity(), &mut attached);
            }
        }
        if let Some(last) = path.last_mut() {
            last.attached = attached;
        }
        match onward.as_slice() {
            [] => break,
            [j] => {
                path.push(Step { joint: (*j).clone(), attached: Vec::new() });
                at = j.child.link.clone();
            }
            many => {
                let names: Vec<&str> = many.iter().map(|j| j.name.as_str()).collect();
                return Err(invalid(
                    tree.name,
                    format!(
                        "not a serial chain: link `{at}` has {} moving branches ({})",
                        many.len(),
                        names.join(", ")
                    ),
                ));
            }
        }
    }
    Ok(Walk { path })
}

/// For every link reachable from `root`, whether its subtree contains a movable joint, by
/// one iterative depth-first pass (a link reached twice is a cycle).
fn movable_subtrees<'a>(
    name: &str,
    root: &'a str,
    children: &HashMap<&'a str, Vec<&'a urdf_rs::Joint>>,
) -> Result<HashMap<&'a str, bool>> {
    let mut result: HashMap<&'a str, bool> = HashMap::new();
    let mut seen: HashSet<&'a str> = HashSet::from([root]);
    // (link, children expanded?)
    let mut stack: Vec<(&'a str, bool)> = vec![(root, false)];
    while let Some((link, expanded)) = stack.pop() {
        let kids = children.get(link).map(Vec::as_slice).unwrap_or_default();
        if expanded {
            let moves = kids.iter().any(|j| movable(j) || result.get(j.child.link.as_str()).copied().unwrap_or(false));
            result.insert(link, moves);
            continue;
        }
        stack.push((link, true));
        for j in kids {
            let child = j.child.link.as_str();
            if !seen.insert(child) {
                return Err(invalid(
                    name,
                    format!("joint `{}`: the description has a cycle (link `{child}` reached twice)", j.name),
                ));
            }
            stack.push((child, false));
        }
    }
    Ok(result)
}

/// The serial chain described by a URDF document, with `N` movable joints and gravity
/// `[0, 0, −9.81]` in the root link's frame.
///
/// Joint `damping` and `friction` (`<dynamics>`) become viscous and Coulomb friction; joint
/// limits are kept for revolute and prismatic joints. URDF carries no rotor inertia.
///
/// # Errors
/// [`RobodynError::InvalidModel`] for malformed XML, a description that is not a serial
/// chain, a non-finite origin, inertial parameter, limit or dynamics value, a negative mass
/// or damping, or more than [`MAX_LINKS`] links (each naming the link or joint);
/// [`RobodynError::DimensionMismatch`] if it does not have `N` movable joints. Loading is
/// linear in the size of the description.
pub fn chain_from_urdf<const N: usize>(xml: &str) -> Result<SerialChain<N>> {
    let robot = parse(xml)?;
    let name = if robot.name.is_empty() { "urdf".to_owned() } else { robot.name.clone() };
    let path = walk(&robot)?.path;
    let count = path.iter().filter(|s| movable(&s.joint)).count();
    if count != N {
        return Err(RobodynError::DimensionMismatch { what: "URDF movable joints", expected: N, got: count });
    }
    let links: HashMap<&str, &urdf_rs::Link> = robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
    let link = |n: &str| links.get(n).copied().ok_or_else(|| invalid(&name, format!("link `{n}` does not exist")));
    let mut bodies: Vec<Body> = Vec::with_capacity(N);
    // Pose of the current link frame in the current body frame (root: identity).
    let mut link_in_body = Transform::identity();
    for step in &path {
        let j = &step.joint;
        let child = link(&j.child.link)?;
        let origin = link_in_body.compose(&pose(&j.origin));
        if movable(j) {
            let axis = Vector3::from(j.axis.xyz.0);
            if axis.norm() <= 1e-12 || !axis.norm().is_finite() {
                return Err(invalid(&name, format!("joint `{}`: zero or non-finite axis", j.name)));
            }
            let ra = z_to(&axis.normalize());
            let pre = origin.compose(&rotation(ra));
            let to_body = rotation(ra.transpose()); // pose of the link frame in the body frame
            let (joint, limits) = match j.joint_type {
                urdf_rs::JointType::Prismatic => (JointType::Prismatic, Some((j.limit.lower, j.limit.upper))),
                urdf_rs::JointType::Revolute => (JointType::Revolute, Some((j.limit.lower, j.limit.upper))),
                _ => (JointType::Revolute, None),
            };
            let (damping, friction) = j.dynamics.as_ref().map_or((0.0, 0.0), |d| (d.damping, d.friction));
            bodies.push(Body {
                name: j.child.link.clone(),
                pre,
                joint,
                offset: 0.0,
                fixed: 0.0,
                inertia: link_inertia(child).to_parent(&to_body),
                armature: 0.0,
                viscous: damping,
                coulomb: (friction, -friction),
                limits,
                distal: to_body,
            });
            link_in_body = to_body;
        } else {
            // Fixed joint on the main chain: the child link is part of the current body.
            link_in_body = origin;
            if let Some(b) = bodies.last_mut() {
                b.inertia += link_inertia(child).to_parent(&link_in_body);
            }
        }
        // Fixed side branches of the child link.
        for (t, n) in &step.attached {
            let placed = link_in_body.compose(t);
            if let Some(b) = bodies.last_mut() {
                b.inertia += link_inertia(link(n)?).to_parent(&placed);
            }
        }
    }
    let tool = match bodies.last() {
        Some(b) => b.distal.inverse().compose(&link_in_body),
        None => Transform::identity(),
    };
    let array: [Body; N] =
        bodies.try_into().map_err(|_| invalid(&name, "joint count changed while building".into()))?;
    Ok(SerialChain::new(name, array, [0.0, 0.0, -9.81])?.with_base_and_tool(Transform::identity(), tool))
}
