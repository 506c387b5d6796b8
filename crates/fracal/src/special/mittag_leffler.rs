//! The two-parameter Mittag-Leffler function, by Garrappa's optimal parabolic contour.

#[cfg(not(feature = "std"))]
use num_traits::Float as _;

use core::f64::consts::PI;

use num_complex::Complex64;

use super::gamma::rgamma;
use crate::error::{FracalError, Result};

/// Largest `α` (the documented range is `0 < α ≤ 2`).
pub const MAX_ALPHA: f64 = 2.0;
/// The documented range of `β`.
pub const BETA_RANGE: (f64, f64) = (-0.5, 5.0);

/// `E_{α,β}(z) = Σ_k z^k / Γ(α k + β)` for complex `z`, `0 < α ≤ 2`, real `−1/2 ≤ β ≤ 5`.
///
/// Three branches, each used only where it is accurate: the power series (`|z| ≤ 2`, at most
/// 400 terms, accepted only without cancellation); for `|z|^{1/α} ≥ 40` the residues of the
/// principal poles plus the asymptotic expansion `−Σ z^{−k}/Γ(β − αk)` of the Hankel integral
/// (accepted only if it reaches the round-off before its terms grow); otherwise
/// Garrappa's optimal-parabolic-contour method (SIAM J. Numer. Anal. 53(3), 2015): `E` is the
/// inverse Laplace transform at `t = 1` of `s^{α−β}/(s^α − z)`, computed by the trapezoidal
/// rule on a parabola `μ (1 + iu)²` chosen between the transform's poles
/// `s_j = |z|^{1/α} e^{i(arg z + 2πj)/α}` to minimise the nodes for the tolerance, plus the
/// residues `s_j^{1−β} e^{s_j}/α` of the poles to its right. At most `2·200 + 1` nodes and 3
/// poles: the cost does not depend on the parameters. Accuracy
/// `|E − Ê| ≤ 1e-14 (1 + |E|)` over the documented range (tested against 50-digit values and
/// a reference implementation).
///
/// # Errors
/// [`FracalError::InvalidParameter`] for `α ∉ (0, 2]`, `β ∉ [−1/2, 5]` or a non-finite
/// argument (outside that β range the contour was measured to lose accuracy, 1e-11 at
/// β = −1 and β = 9: its error analysis assumes a bounded `s^{−β}` growth);
/// [`FracalError::NotComputable`] if the value overflows (`z^{1/α}` beyond ≈ 709).
///
/// ```
/// use num_complex::Complex64;
/// // E_{1,1}(z) = exp(z); E_{1,2}(0) = 1.
/// let e = fracal::mittag_leffler(1.0, 1.0, Complex64::new(-2.0, 0.0))?;
/// assert!((e.re - (-2.0f64).exp()).abs() < 1e-15);
/// assert!((fracal::mittag_leffler_real(1.0, 2.0, 0.0)? - 1.0).abs() < 1e-15);
/// # Ok::<(), fracal::FracalError>(())
/// ```
pub fn mittag_leffler(alpha: f64, beta: f64, z: Complex64) -> Result<Complex64> {
    if !(alpha.is_finite() && alpha > 0.0 && alpha <= MAX_ALPHA) {
        return Err(FracalError::InvalidParameter { name: "alpha", value: alpha, reason: "must be in (0, 2]" });
    }
    if !(beta >= BETA_RANGE.0 && beta <= BETA_RANGE.1) {
        return Err(FracalError::InvalidParameter { name: "beta", value: beta, reason: "must be in [-0.5, 5]" });
    }
    for (name, value) in [("z.re", z.re), ("z.im", z.im)] {
        if !value.is_finite() {
            return Err(FracalError::InvalidParameter { name, value, reason: "must be finite" });
        }
    }
    let v = series(alpha, beta, z).or_else(|| asymptotic(alpha, beta, z)).unwrap_or_else(|| contour(alpha, beta, z));
    let value = if z.im == 0.0 { Complex64::new(v.re, 0.0) } else { v };
    if value.re.is_finite() && value.im.is_finite() {
        Ok(value)
    } else {
        Err(FracalError::NotComputable { what: "Mittag-Leffler function (the value overflows)" })
    }
}

/// `E_{α,β}(x)` for real `x`: the real part of [`mittag_leffler`].
///
/// # Errors
/// As [`mittag_leffler`].
pub fn mittag_leffler_real(alpha: f64, beta: f64, x: f64) -> Result<f64> {
    mittag_leffler(alpha, beta, Complex64::new(x, 0.0)).map(|v| v.re)
}

/// The power series, where it is accurate: `|z| ≤ 2`, converged within 400 terms, and no
/// term larger than 10 (1 + |sum|) (so that the rounding of the largest stays below 1e-15
/// of the result). `None` otherwise.
fn series(alpha: f64, beta: f64, z: Complex64) -> Option<Complex64> {
    if z.norm() > 2.0 {
        return None;
    }
    let mut sum = Complex64::new(rgamma(beta), 0.0);
    let mut biggest = sum.norm();
    let mut power = Complex64::new(1.0, 0.0);
    for k in 1..400 {
        power *= z;
        let term = power * rgamma(alpha * f64::from(k) + beta);
        sum += term;
        biggest = biggest.max(term.norm());
        // Every later term is below |z|^k times the largest |1/Γ| beyond αk + β ≥ 1.5 (at
        // most 1.13): stop once that is below the round-off.
        if k > 2 && alpha * f64::from(k) + beta > 1.5 && power.norm() < 1e-17 * (1.0 + sum.norm()) {
            return (biggest <= 10.0 * (1.0 + sum.norm())).then_some(sum);
        }
    }
    None
}

/// The poles `s_j = |z|^{1/α} e^{i(arg z + 2πj)/α}` of the transform on the principal sheet
/// (`|arg s_j| < π`): at most three for `α ≤ 2`.
fn principal_poles(alpha: f64, z: Complex64, out: &mut [Complex64; 4]) -> usize {
    let theta = z.arg();
    let kmin = (-alpha / 2.0 - theta / (2.0 * PI)).ceil() as i64;
    let kmax = (alpha / 2.0 - theta / (2.0 * PI)).floor() as i64;
    let r = z.norm().powf(1.0 / alpha);
    let mut n = 0;
    for k in kmin..=kmax {
        if n == out.len() {
            break;
        }
        out[n] = Complex64::from_polar(r, (theta + 2.0 * PI * k as f64) / alpha);
        n += 1;
    }
    n
}

/// For large `|z|^{1/α}`: the residues of every principal pole plus the asymptotic
/// expansion of the Hankel integral, `−Σ_{k≥1} z^{−k}/Γ(β − αk)`, summed to its smallest
/// term. `None` where that term is not below the round-off (then the contour is used).
fn asymptotic(alpha: f64, beta: f64, z: Complex64) -> Option<Complex64> {
    let r = z.norm();
    if r.powf(1.0 / alpha) < 40.0 {
        return None;
    }
    let mut poles = [Complex64::new(0.0, 0.0); 4];
    let n = principal_poles(alpha, z, &mut poles);
    let mut sum = Complex64::new(0.0, 0.0);
    for s in &poles[..n] {
        // Poles on the branch cut (arg s = ±π) are not residues of the principal sheet.
        if s.arg().abs() < PI - 1e-12 {
            sum += s.powf(1.0 - beta) * s.exp() / alpha;
        }
    }
    let inv = z.inv();
    let mut power = Complex64::new(1.0, 0.0);
    // The last nonzero term (1/Γ vanishes at the poles β − αk ∈ {0, −1, …}).
    let mut last = f64::INFINITY;
    for k in 1..200 {
        power *= inv;
        let g = rgamma(beta - alpha * f64::from(k));
        if g.abs() < f64::MIN_POSITIVE {
            continue;
        }
        let term = power * g;
        let size = term.norm();
        sum -= term;
        let floor = 1e-17 * (1.0 + sum.norm());
        if size < floor && last < 1e3 * floor {
            return Some(sum);
        }
        // An asymptotic series: once its terms grow it has given all it can.
        if size > last {
            return None;
        }
        last = size;
    }
    None
}

/// `log` of the target accuracy of the contour integral.
const LOG_EPSILON: f64 = -34.538_776_394_910_684; // ln(1e-15)
/// `log` of the unit round-off.
const LOG_EPS: f64 = -36.043_653_389_117_15; // ln(2^-52)

/// The inverse Laplace transform by the optimal parabolic contour (Garrappa 2015, §3–4).
fn contour(alpha: f64, beta: f64, lambda: Complex64) -> Complex64 {
    let theta = lambda.arg();
    let kmin = (-alpha / 2.0 - theta / (2.0 * PI)).ceil() as i64;
    let kmax = (alpha / 2.0 - theta / (2.0 * PI)).floor() as i64;
    let r = lambda.norm().powf(1.0 / alpha);
    // Poles of the transform on the principal sheet, with φ(s) = (Re s + |s|)/2.
    let mut poles: [(f64, Complex64); 4] = [(0.0, Complex64::new(0.0, 0.0)); 4];
    let mut n_poles = 0;
    for k in kmin..=kmax {
        if n_poles == poles.len() {
            break;
        }
        let s = Complex64::from_polar(r, (theta + 2.0 * PI * k as f64) / alpha);
        let phi = (s.re + s.norm()) / 2.0;
        poles[n_poles] = (phi, s);
        n_poles += 1;
    }
    let poles = &mut poles[..n_poles];
    poles.sort_by(|a, b| a.0.total_cmp(&b.0));
    // The singular points: the origin (branch point), then the poles with φ > 0, then +∞.
    let mut phi = [0.0f64; 6];
    let mut s_star = [Complex64::new(0.0, 0.0); 5];
    let mut j1 = 1;
    for &(p, s) in poles.iter() {
        if p > 1e-15 {
            phi[j1] = p;
            s_star[j1] = s;
            j1 += 1;
        }
    }
    phi[j1] = f64::INFINITY;
    // Strengths of the singularities (Garrappa's p_j, q_j).
    let p = |j: usize| {
        if j == 0 { (-2.0 * (alpha - beta + 1.0)).max(0.0) } else { 1.0 }
    };
    let q = |j: usize| if j + 1 < j1 { 1.0 } else { f64::INFINITY };

    let mut log_epsilon = LOG_EPSILON;
    let (mu, h, n, first_residue) = loop {
        let mut best: Option<(f64, f64, f64, usize)> = None;
        for j in 0..j1 {
            // Admissible regions: round-off under control, a non-empty strip.
            if !(phi[j] < (log_epsilon - LOG_EPS) && phi[j] < phi[j + 1]) {
                continue;
            }
            let (muj, hj, nj) = if j + 1 < j1 {
                optimal_bounded(phi[j], phi[j + 1], p(j), q(j), log_epsilon)
            } else {
                optimal_unbounded(phi[j], p(j), log_epsilon)
            };
            if nj.is_finite() && best.is_none_or(|b| nj < b.2) {
                best = Some((muj, hj, nj, j + 1));
            }
        }
        match best {
            Some(b) if b.2 <= 200.0 => break b,
            // Too many nodes for this accuracy: relax it by a decade (Garrappa's rule).
            _ if log_epsilon < -2.3 => log_epsilon += core::f64::consts::LN_10,
            Some(b) => break b,
            None => return Complex64::new(f64::NAN, f64::NAN),
        }
    };
    let n = n as i64;
    let mut integral = Complex64::new(0.0, 0.0);
    for k in -n..=n {
        let u = h * k as f64;
        let zk = Complex64::new(1.0, u) * Complex64::new(1.0, u) * mu;
        let dz = Complex64::new(-2.0 * mu * u, 2.0 * mu);
        let f = zk.powf(alpha - beta) / (zk.powf(alpha) - lambda) * dz;
        integral += zk.exp() * f;
    }
    integral *= Complex64::new(0.0, -h / (2.0 * PI)); // h Σ / (2πi)
    // Residues of the poles to the right of the contour.
    let mut residues = Complex64::new(0.0, 0.0);
    for s in &s_star[first_residue..j1] {
        residues += s.powf(1.0 - beta) * s.exp() / alpha;
    }
    integral + residues
}

/// Optimal `(μ, h, N)` for the region between two singular points (`φ_j < φ_{j+1}`), as in
/// Garrappa's `OptimalParam_RB`.
fn optimal_bounded(phi_j: f64, phi_j1: f64, pj: f64, qj: f64, log_epsilon: f64) -> (f64, f64, f64) {
    let fac = 1.01;
    let f_max = (log_epsilon - LOG_EPS).exp();
    let sq_j = phi_j.sqrt();
    let threshold = 2.0 * (log_epsilon - LOG_EPS).sqrt();
    let sq_j1 = phi_j1.sqrt().min(threshold - sq_j);
    let tiny = 1e-14;
    let (f_bar, sqbar_j, sqbar_j1) = if pj < tiny && qj < tiny {
        (1.0, sq_j, sq_j1)
    } else if pj < tiny {
        let f_min = if sq_j > 0.0 { fac * (sq_j / (sq_j1 - sq_j)).powf(qj) } else { fac };
        if f_min >= f_max {
            return (0.0, 0.0, f64::INFINITY);
        }
        let f_bar = f_min + f_min / f_max * (f_max - f_min);
        let fq = f_bar.powf(-1.0 / qj);
        (f_bar, sq_j, (2.0 * sq_j1 - fq * sq_j) / (2.0 + fq))
    } else if qj < tiny {
        let f_min = fac * (sq_j1 / (sq_j1 - sq_j)).powf(pj);
        if f_min >= f_max {
            return (0.0, 0.0, f64::INFINITY);
        }
        let f_bar = f_min + f_min / f_max * (f_max - f_min);
        let fp = f_bar.powf(-1.0 / pj);
        (f_bar, (2.0 * sq_j + fp * sq_j1) / (2.0 - fp), sq_j1)
    } else {
        let mut f_min = fac * ((sq_j + sq_j1) / (sq_j1 - sq_j)).powf(pj.max(qj));
        if f_min >= f_max {
            return (0.0, 0.0, f64::INFINITY);
        }
        f_min = f_min.max(1.5);
        let f_bar = f_min + f_min / f_max * (f_max - f_min);
        let fp = f_bar.powf(-1.0 / pj);
        let fq = if qj.is_finite() { f_bar.powf(-1.0 / qj) } else { 1.0 };
        let w = -phi_j1 / log_epsilon;
        let den = 2.0 + w - (1.0 + w) * fp + fq;
        (
            f_bar,
            ((2.0 + w + fq) * sq_j + fp * sq_j1) / den,
            (-(1.0 + w) * fq * sq_j + (2.0 + w - (1.0 + w) * fp) * sq_j1) / den,
        )
    };
    let log_eps_bar = log_epsilon - f_bar.ln();
    let w = -sqbar_j1 * sqbar_j1 / log_eps_bar;
    let mu = (((1.0 + w) * sqbar_j + sqbar_j1) / (2.0 + w)).powi(2);
    let h = -2.0 * PI / log_eps_bar * (sqbar_j1 - sqbar_j) / ((1.0 + w) * sqbar_j + sqbar_j1);
    let n = ((1.0 - log_eps_bar / mu).sqrt() / h).ceil();
    if mu > 0.0 && h > 0.0 && n.is_finite() { (mu, h, n) } else { (0.0, 0.0, f64::INFINITY) }
}

/// Optimal `(μ, h, N)` for the region to the right of the last singular point, as in
/// Garrappa's `OptimalParam_RU`.
fn optimal_unbounded(phi_j: f64, pj: f64, log_epsilon: f64) -> (f64, f64, f64) {
    let sq_phi_j = phi_j.sqrt();
    let mut phibar = if phi_j > 0.0 { phi_j * 1.01 } else { 0.01 };
    let mut sqbar = phibar.sqrt();
    let (f_min, f_max, f_tar) = (1.0, 10.0, 5.0f64);
    let (mut n, mut a, mut sq_mu);
    let mut guard = 0;
    loop {
        let phi_t = phibar;
        let log_eps_phi_t = log_epsilon / phi_t;
        n = (phi_t / PI * (1.0 - 1.5 * log_eps_phi_t + (1.0 - 2.0 * log_eps_phi_t).sqrt())).ceil();
        a = PI * n / phi_t;
        sq_mu = sqbar * (4.0 - a).abs() / (7.0 - (1.0 + 12.0 * a).sqrt()).abs();
        let fbar = ((sqbar - sq_phi_j) / sq_mu).powf(-pj);
        guard += 1;
        if pj < 1e-14 || (f_min < fbar && fbar < f_max) || guard > 50 {
            break;
        }
        sqbar = f_tar.powf(-1.0 / pj) * sq_mu + sq_phi_j;
        phibar = sqbar * sqbar;
    }
    let mut mu = sq_mu * sq_mu;
    let mut h = (-3.0 * a - 2.0 + 2.0 * (1.0 + 12.0 * a).sqrt()) / (4.0 - a) / n;
    // Keep the round-off under control (μ beyond the threshold amplifies it).
    let threshold = log_epsilon - LOG_EPS;
    if mu > threshold {
        let qq = if pj.abs() < 1e-14 { 0.0 } else { f_tar.powf(-1.0 / pj) * mu.sqrt() };
        let phibar = (qq + phi_j.sqrt()).powi(2);
        if phibar < threshold {
            let w = (LOG_EPS / (LOG_EPS - log_epsilon)).sqrt();
            let u = (-phibar / LOG_EPS).sqrt();
            mu = threshold;
            n = (w * log_epsilon / 2.0 / PI / (u * w - 1.0)).ceil();
            h = (LOG_EPS / (LOG_EPS - log_epsilon)).sqrt() / n;
        } else {
            return (0.0, 0.0, f64::INFINITY);
        }
    }
    if mu > 0.0 && h > 0.0 && n.is_finite() && n > 0.0 { (mu, h, n) } else { (0.0, 0.0, f64::INFINITY) }
}
