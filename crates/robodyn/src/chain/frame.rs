//! Joint transforms specialised for the shapes DH frames take.
//!
//! A joint's transform is `pre · Rz(θ) · Tz(d)`: a fixed rotation and translation, then the
//! joint's own rotation about (or translation along) z. DH pre-rotations are rotations about
//! x, most often by 0 or ±90°, which are permutations with signs; the algorithms apply them
//! as such instead of as 3 × 3 products. This is where `robodyn` gains over a general
//! spatial-algebra library on DH models.

use crate::spatial::{Force, Inertia, Mat3, Motion, Transform, Vec3};

/// The fixed pre-rotation of a joint, classified once when the chain is built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum PreRot {
    Identity,
    /// Rotation about x by +90°.
    XPos90,
    /// Rotation about x by −90°.
    XNeg90,
    /// Rotation about x with cosine `c` and sine `s`.
    X {
        c: f64,
        s: f64,
    },
    General(Mat3),
}

impl PreRot {
    /// Classifies a rotation matrix (within 1e-15 of a special form).
    pub(crate) fn classify(e: &Mat3) -> Self {
        let near = |a: f64, b: f64| (a - b).abs() < 1e-15;
        let x_axis_fixed = near(e[(0, 0)], 1.0)
            && near(e[(0, 1)], 0.0)
            && near(e[(0, 2)], 0.0)
            && near(e[(1, 0)], 0.0)
            && near(e[(2, 0)], 0.0);
        if !x_axis_fixed {
            return PreRot::General(*e);
        }
        let (c, s) = (e[(1, 1)], e[(2, 1)]);
        if !(near(e[(2, 2)], c) && near(e[(1, 2)], -s)) {
            return PreRot::General(*e);
        }
        if near(c, 1.0) && near(s, 0.0) {
            PreRot::Identity
        } else if near(c, 0.0) && near(s, 1.0) {
            PreRot::XPos90
        } else if near(c, 0.0) && near(s, -1.0) {
            PreRot::XNeg90
        } else {
            PreRot::X { c, s }
        }
    }

    /// `R v`.
    #[inline(always)]
    fn mul(&self, v: &Vec3) -> Vec3 {
        match *self {
            PreRot::Identity => *v,
            PreRot::XPos90 => Vec3::new(v.x, -v.z, v.y),
            PreRot::XNeg90 => Vec3::new(v.x, v.z, -v.y),
            PreRot::X { c, s } => Vec3::new(v.x, c * v.y - s * v.z, s * v.y + c * v.z),
            PreRot::General(e) => e * v,
        }
    }

    /// `Rᵀ v`.
    #[inline(always)]
    fn mul_t(&self, v: &Vec3) -> Vec3 {
        match *self {
            PreRot::Identity => *v,
            PreRot::XPos90 => Vec3::new(v.x, v.z, -v.y),
            PreRot::XNeg90 => Vec3::new(v.x, -v.z, v.y),
            PreRot::X { c, s } => Vec3::new(v.x, c * v.y + s * v.z, -s * v.y + c * v.z),
            PreRot::General(e) => e.transpose() * v,
        }
    }

    /// `R M Rᵀ` for a symmetric `M`, written out for the special rotations.
    #[inline(always)]
    fn conj_sym(&self, m: &Mat3) -> Mat3 {
        let (xx, xy, xz, yy, yz, zz) = (m[(0, 0)], m[(0, 1)], m[(0, 2)], m[(1, 1)], m[(1, 2)], m[(2, 2)]);
        match *self {
            PreRot::Identity => *m,
            // R v = (x, −z, y): M' = [[xx, −xz, xy], [−xz, zz, −yz], [xy, −yz, yy]].
            PreRot::XPos90 => Mat3::new(xx, -xz, xy, -xz, zz, -yz, xy, -yz, yy),
            // R v = (x, z, −y): M' = [[xx, xz, −xy], [xz, zz, −yz], [−xy, −yz, yy]].
            PreRot::XNeg90 => Mat3::new(xx, xz, -xy, xz, zz, -yz, -xy, -yz, yy),
            PreRot::X { c, s } => {
                let (cc, ss, cs) = (c * c, s * s, c * s);
                let nyy = cc * yy - 2.0 * cs * yz + ss * zz;
                let nzz = ss * yy + 2.0 * cs * yz + cc * zz;
                let nyz = cs * (yy - zz) + (cc - ss) * yz;
                let nxy = c * xy - s * xz;
                let nxz = s * xy + c * xz;
                Mat3::new(xx, nxy, nxz, nxy, nyy, nyz, nxz, nyz, nzz)
            }
            PreRot::General(e) => e * m * e.transpose(),
        }
    }

    /// `R M Rᵀ`.
    #[inline(always)]
    fn conj(&self, m: &Mat3) -> Mat3 {
        match *self {
            PreRot::Identity => *m,
            PreRot::General(e) => e * m * e.transpose(),
            _ => {
                // Columns of M Rᵀ are M (rows of R)ᵀ… apply R to the columns, then to the rows.
                let cols = Mat3::from_columns(&[
                    self.mul(&m.column(0).into()),
                    self.mul(&m.column(1).into()),
                    self.mul(&m.column(2).into()),
                ]);
                let t = cols.transpose();
                Mat3::from_columns(&[
                    self.mul(&t.column(0).into()),
                    self.mul(&t.column(1).into()),
                    self.mul(&t.column(2).into()),
                ])
                .transpose()
            }
        }
    }
}

/// The fixed pre-translation of a joint, classified once when the chain is built (DH
/// translations are along x).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum PreTrans {
    Zero,
    /// `(a, 0, 0)`.
    X(f64),
    General(Vec3),
}

impl PreTrans {
    pub(crate) fn classify(r: &Vec3) -> Self {
        if r.y.abs() <= 0.0 && r.z.abs() <= 0.0 {
            if r.x.abs() <= 0.0 { PreTrans::Zero } else { PreTrans::X(r.x) }
        } else {
            PreTrans::General(*r)
        }
    }

    #[inline(always)]
    fn vector(&self) -> Vec3 {
        match *self {
            PreTrans::Zero => Vec3::zeros(),
            PreTrans::X(a) => Vec3::new(a, 0.0, 0.0),
            PreTrans::General(r) => r,
        }
    }

    /// `w × r`.
    #[inline(always)]
    fn cross_from(&self, w: &Vec3) -> Vec3 {
        match *self {
            PreTrans::Zero => Vec3::zeros(),
            PreTrans::X(a) => Vec3::new(0.0, w.z * a, -w.y * a),
            PreTrans::General(r) => w.cross(&r),
        }
    }

    /// `r × f`.
    #[inline(always)]
    fn cross(&self, f: &Vec3) -> Vec3 {
        match *self {
            PreTrans::Zero => Vec3::zeros(),
            PreTrans::X(a) => Vec3::new(0.0, -a * f.z, a * f.y),
            PreTrans::General(r) => r.cross(f),
        }
    }

    /// The parallel-axis shift of an inertia by this translation.
    #[inline(always)]
    fn shift(&self, i: &Inertia) -> Inertia {
        match *self {
            PreTrans::Zero => *i,
            PreTrans::X(a) => {
                let (m, h, io) = (i.m, i.h, i.io);
                let g = 2.0 * h.x * a + m * a * a;
                let (yy, zz) = (io[(1, 1)] + g, io[(2, 2)] + g);
                let (xy, xz, yz) = (io[(0, 1)] - a * h.y, io[(0, 2)] - a * h.z, io[(1, 2)]);
                Inertia {
                    m,
                    h: Vec3::new(h.x + m * a, h.y, h.z),
                    io: Mat3::new(io[(0, 0)], xy, xz, xy, yy, yz, xz, yz, zz),
                }
            }
            PreTrans::General(r) => translate(i, &r),
        }
    }
}

/// `Rz(θ) v` for cosine `c`, sine `s`.
#[inline(always)]
fn rz(c: f64, s: f64, v: &Vec3) -> Vec3 {
    Vec3::new(c * v.x - s * v.y, s * v.x + c * v.y, v.z)
}

/// `Rz(θ)ᵀ v`.
#[inline(always)]
fn rz_t(c: f64, s: f64, v: &Vec3) -> Vec3 {
    Vec3::new(c * v.x + s * v.y, -s * v.x + c * v.y, v.z)
}

/// `Rz(θ) M Rz(θ)ᵀ` for a symmetric `M`.
#[inline(always)]
fn rz_conj_sym(c: f64, s: f64, m: &Mat3) -> Mat3 {
    let (xx, xy, xz, yy, yz, zz) = (m[(0, 0)], m[(0, 1)], m[(0, 2)], m[(1, 1)], m[(1, 2)], m[(2, 2)]);
    let (cc, ss, cs) = (c * c, s * s, c * s);
    let nxx = cc * xx - 2.0 * cs * xy + ss * yy;
    let nyy = ss * xx + 2.0 * cs * xy + cc * yy;
    let nxy = cs * (xx - yy) + (cc - ss) * xy;
    let nxz = c * xz - s * yz;
    let nyz = s * xz + c * yz;
    Mat3::new(nxx, nxy, nxz, nxy, nyy, nyz, nxz, nyz, zz)
}

/// `Rz(θ) M Rz(θ)ᵀ` for a general `M`.
#[inline(always)]
fn rz_conj(c: f64, s: f64, m: &Mat3) -> Mat3 {
    let r = Mat3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0);
    r * m * r.transpose()
}

/// Parallel-axis shift of an inertia by `t` (the child origin in the parent's coordinates,
/// same axes): `h + m t`, `io + (2 h·t + m|t|²) 1 − (h tᵀ + t hᵀ + m t tᵀ)`, written out.
#[inline(always)]
fn translate(i: &Inertia, t: &Vec3) -> Inertia {
    let (m, h, io) = (i.m, i.h, i.io);
    let (hx, hy, hz, tx, ty, tz) = (h.x, h.y, h.z, t.x, t.y, t.z);
    let xx = io[(0, 0)] + 2.0 * (hy * ty + hz * tz) + m * (ty * ty + tz * tz);
    let yy = io[(1, 1)] + 2.0 * (hx * tx + hz * tz) + m * (tx * tx + tz * tz);
    let zz = io[(2, 2)] + 2.0 * (hx * tx + hy * ty) + m * (tx * tx + ty * ty);
    let xy = io[(0, 1)] - (hx * ty + tx * hy + m * tx * ty);
    let xz = io[(0, 2)] - (hx * tz + tx * hz + m * tx * tz);
    let yz = io[(1, 2)] - (hy * tz + ty * hz + m * ty * tz);
    Inertia {
        m,
        h: Vec3::new(hx + m * tx, hy + m * ty, hz + m * tz),
        io: Mat3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz),
    }
}

/// [`translate`] along z by `d`.
#[inline(always)]
fn translate_z(i: &Inertia, d: f64) -> Inertia {
    let (m, h, io) = (i.m, i.h, i.io);
    let xx = io[(0, 0)] + 2.0 * h.z * d + m * d * d;
    let yy = io[(1, 1)] + 2.0 * h.z * d + m * d * d;
    let xz = io[(0, 2)] - h.x * d;
    let yz = io[(1, 2)] - h.y * d;
    let xy = io[(0, 1)];
    Inertia { m, h: Vec3::new(h.x, h.y, h.z + m * d), io: Mat3::new(xx, xy, xz, xy, yy, yz, xz, yz, io[(2, 2)]) }
}

/// A joint's transform at one configuration: `pre (rotation, translation) · Rz(θ) · Tz(d)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct JointFrame<'a> {
    pub rot: &'a PreRot,
    pub r: &'a PreTrans,
    pub c: f64,
    pub s: f64,
    pub d: f64,
}

impl JointFrame<'_> {
    /// Motion in parent coordinates → child coordinates.
    #[inline(always)]
    pub(crate) fn motion_to_child(&self, m: &Motion) -> Motion {
        let w1 = self.rot.mul_t(&m.w);
        let v1 = self.rot.mul_t(&(m.v + self.r.cross_from(&m.w)));
        // + w1 × (0, 0, d)
        let v1 = Vec3::new(v1.x + w1.y * self.d, v1.y - w1.x * self.d, v1.z);
        Motion { w: rz_t(self.c, self.s, &w1), v: rz_t(self.c, self.s, &v1) }
    }

    /// Force in child coordinates → parent coordinates.
    #[inline(always)]
    pub(crate) fn force_to_parent(&self, f: &Force) -> Force {
        let f1 = rz(self.c, self.s, &f.f);
        let n1 = rz(self.c, self.s, &f.n);
        // + (0, 0, d) × f1
        let n1 = Vec3::new(n1.x - self.d * f1.y, n1.y + self.d * f1.x, n1.z);
        let fp = self.rot.mul(&f1);
        Force { n: self.rot.mul(&n1) + self.r.cross(&fp), f: fp }
    }

    /// A rigid-body inertia in child coordinates → parent coordinates.
    #[inline(always)]
    pub(crate) fn inertia_to_parent(&self, i: &Inertia) -> Inertia {
        let rotated = Inertia { m: i.m, h: rz(self.c, self.s, &i.h), io: rz_conj_sym(self.c, self.s, &i.io) };
        let pre = translate_z(&rotated, self.d);
        let turned = Inertia { m: pre.m, h: self.rot.mul(&pre.h), io: self.rot.conj_sym(&pre.io) };
        self.r.shift(&turned)
    }

    /// Rotates a 3 × 3 block by the whole rotation `P Rz`.
    #[inline(always)]
    fn conj_block(&self, m: &Mat3, symmetric: bool) -> Mat3 {
        if symmetric {
            self.rot.conj_sym(&rz_conj_sym(self.c, self.s, m))
        } else {
            self.rot.conj(&rz_conj(self.c, self.s, m))
        }
    }

    /// An articulated inertia (blocks `[[A, B], [Bᵀ, C]]` on `(w; v)`) in child coordinates →
    /// parent coordinates: `Xᵀ I X`.
    #[inline(always)]
    pub(crate) fn articulated_to_parent(&self, ia: &Articulated) -> Articulated {
        // Rotate all blocks by R = P Rz; the translation is t = r + P (0, 0, d).
        let a = self.conj_block(&ia.a, true);
        let b = self.conj_block(&ia.b, false);
        let c = self.conj_block(&ia.c, true);
        let t = self.r.vector() + self.rot.mul(&Vec3::new(0.0, 0.0, self.d));
        let tx = crate::spatial::skew(&t);
        let bt = b * tx;
        let ct = c * tx;
        Articulated { a: a + tx * b.transpose() - bt - tx * ct, b: b + tx * c, c }
    }

    /// As a general transform (for kinematics).
    #[cfg_attr(not(test), allow(dead_code))]
    pub(crate) fn as_transform(&self) -> Transform {
        let e_pre = match self.rot {
            PreRot::General(e) => *e,
            other => Mat3::from_columns(&[other.mul(&Vec3::x()), other.mul(&Vec3::y()), other.mul(&Vec3::z())]),
        };
        let ez = Mat3::new(self.c, -self.s, 0.0, self.s, self.c, 0.0, 0.0, 0.0, 1.0);
        Transform { e: e_pre * ez, r: self.r.vector() + e_pre.column(2) * self.d }
    }
}

/// A 6 × 6 articulated-body inertia in blocks: momentum `n = A w + B v`, `f = Bᵀ w + C v`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Articulated {
    pub a: Mat3,
    pub b: Mat3,
    pub c: Mat3,
}

impl Articulated {
    pub(crate) fn from_inertia(i: &Inertia) -> Self {
        let hx = crate::spatial::skew(&i.h);
        Self { a: i.io, b: hx, c: Mat3::identity() * i.m }
    }

    pub(crate) fn apply(&self, m: &Motion) -> Force {
        Force { n: self.a * m.w + self.b * m.v, f: self.b.transpose() * m.w + self.c * m.v }
    }
}

impl core::ops::AddAssign for Articulated {
    fn add_assign(&mut self, o: Articulated) {
        self.a += o.a;
        self.b += o.b;
        self.c += o.c;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frames() -> Vec<(PreRot, PreTrans)> {
        let general = *nalgebra::Rotation3::from_euler_angles(0.3, -1.1, 2.0).matrix();
        let (c, s) = (0.7f64.cos(), 0.7f64.sin());
        [PreRot::Identity, PreRot::XPos90, PreRot::XNeg90, PreRot::X { c, s }, PreRot::General(general)]
            .into_iter()
            .flat_map(|rot| {
                [PreTrans::Zero, PreTrans::X(0.4), PreTrans::General(Vec3::new(0.4, -0.2, 0.9))].map(|r| (rot, r))
            })
            .collect()
    }

    /// The specialised transforms equal the general (rotation, translation) ones.
    #[test]
    fn specialised_transforms_equal_general_ones() {
        let m = Motion { w: Vec3::new(0.3, -1.0, 2.0), v: Vec3::new(-0.5, 0.7, 0.1) };
        let f = Force { n: Vec3::new(1.0, 2.0, -3.0), f: Vec3::new(-0.4, 0.2, 0.8) };
        let i = Inertia::from_com(
            2.5,
            &Vec3::new(0.1, -0.3, 0.2),
            &Mat3::new(0.3, 0.01, -0.02, 0.01, 0.2, 0.03, -0.02, 0.03, 0.1),
        );
        for (rot, r) in frames() {
            let x = JointFrame { rot: &rot, r: &r, c: 1.3f64.cos(), s: 1.3f64.sin(), d: -0.35 };
            let t = x.as_transform();
            let (a, b) = (x.motion_to_child(&m), t.motion_to_child(&m));
            assert!((a.w - b.w).norm() < 1e-14 && (a.v - b.v).norm() < 1e-14, "{:?}", x.rot);
            let (a, b) = (x.force_to_parent(&f), t.force_to_parent(&f));
            assert!((a.n - b.n).norm() < 1e-14 && (a.f - b.f).norm() < 1e-14, "{:?}", x.rot);
            let (a, b) = (x.inertia_to_parent(&i), i.to_parent(&t));
            assert!((a.h - b.h).norm() < 1e-14 && (a.io - b.io).abs().max() < 1e-14, "{:?}", x.rot);
            // Articulated: Xᵀ I X applied to a motion equals force_to_parent(I (X m)).
            let art = Articulated::from_inertia(&i);
            let up = x.articulated_to_parent(&art);
            let lhs = up.apply(&m);
            let rhs = x.force_to_parent(&art.apply(&x.motion_to_child(&m)));
            assert!((lhs.n - rhs.n).norm() < 1e-13 && (lhs.f - rhs.f).norm() < 1e-13, "{:?}", x.rot);
        }
    }

    #[test]
    fn classification() {
        let rx = |a: f64| Mat3::new(1.0, 0.0, 0.0, 0.0, a.cos(), -a.sin(), 0.0, a.sin(), a.cos());
        assert_eq!(PreRot::classify(&Mat3::identity()), PreRot::Identity);
        assert_eq!(PreRot::classify(&rx(core::f64::consts::FRAC_PI_2)), PreRot::XPos90);
        assert_eq!(PreRot::classify(&rx(-core::f64::consts::FRAC_PI_2)), PreRot::XNeg90);
        assert!(matches!(PreRot::classify(&rx(0.3)), PreRot::X { .. }));
        assert!(matches!(
            PreRot::classify(&nalgebra::Rotation3::from_euler_angles(0.1, 0.2, 0.3).into_inner()),
            PreRot::General(_)
        ));
    }
}
