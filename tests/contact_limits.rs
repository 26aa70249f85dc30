//! Limits of the rolling contact against results computed here by a second path: the
//! quasi-static cleat against a static contact solve written in this file, the slip stiffness
//! against the brush model on the tyre's own tread and carcass, and the cleat measurement.

use crate::util;
use rolltyre::contact::simulate::{HubRecord, Simulation};
use rolltyre::road::FootprintMode;

fn cleat_road() -> String {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("roads/cleat-10mm-x-20mm.road.toml");
    format!("road={}", toml::Value::String(p.to_string_lossy().into_owned()))
}

const FLAT: &str = "road={ spacing_m = 0.002, lead_in_m = 0.5, section = [{ kind = \"flat\", length_m = 30.0 }] }";

/// Solve `A x = b` in place (dense, partial pivoting; `a` row-major n × n).
fn gauss(mut a: Vec<f64>, n: usize, b: &mut [f64]) {
    for c in 0..n {
        let p = (c..n).max_by(|&i, &j| a[i * n + c].abs().total_cmp(&a[j * n + c].abs())).unwrap();
        if p != c {
            for k in 0..n {
                a.swap(c * n + k, p * n + k);
            }
            b.swap(c, p);
        }
        let d = a[c * n + c];
        for r in c + 1..n {
            let f = a[r * n + c] / d;
            if f != 0.0 {
                for k in c..n {
                    a[r * n + k] -= f * a[c * n + k];
                }
                b[r] -= f * b[c];
            }
        }
    }
    for c in (0..n).rev() {
        let s: f64 = (c + 1..n).map(|k| a[c * n + k] * b[k]).sum();
        b[c] = (b[c] - s) / a[c * n + c];
    }
}

/// The points' static compliance in e1 components, `c[a][b][i·Nc + j]` = displacement of point
/// i along a per unit force at point j along b (a, b ∈ {x, y}), from the modal base alone:
/// `Σ_k φ_k,a(i) φ_k,b(j) / ω_k²` (the non-rotating tyre's K = V; no Ω terms).
fn modal_static_compliance(sim: &Simulation) -> [[Vec<f64>; 2]; 2] {
    let nc = sim.points.len();
    let rows = sim.points.cartesian_rows(&sim.base);
    let w = &sim.base.omega_rad_per_s;
    let m = w.len();
    let blk = |a: usize, b: usize| {
        let mut c = vec![0.0; nc * nc];
        for i in 0..nc {
            for j in 0..nc {
                c[i * nc + j] = (0..m).map(|k| rows[a][(i, k)] * rows[b][(j, k)] / (w[k] * w[k])).sum();
            }
        }
        c
    };
    [[blk(0, 0), blk(0, 1)], [blk(1, 0), blk(1, 1)]]
}

/// The same with the rotating model's K(Ω) (centrifugal softening, prestress, the damping's
/// Ω D P_d): `C K(Ω)⁻¹ Cᵀ`, the steady (∂/∂t = 0) response in the Eulerian frame.
fn rotating_static_compliance(sim: &Simulation) -> [[Vec<f64>; 2]; 2] {
    let nc = sim.points.len();
    let rows = sim.points.cartesian_rows(&sim.base);
    let k = sim.model.matrices(sim.omega_rad_per_s).K;
    let m = k.nrows();
    let kk: Vec<f64> = (0..m * m).map(|p| k[(p / m, p % m)]).collect();
    // K⁻¹ Cᵀ for the x and y rows of every point.
    let mut kinv_ct = [vec![0.0; m * nc], vec![0.0; m * nc]];
    for b in 0..2 {
        for j in 0..nc {
            let mut col: Vec<f64> = (0..m).map(|q| rows[b][(j, q)]).collect();
            gauss(kk.clone(), m, &mut col);
            kinv_ct[b][j * m..(j + 1) * m].copy_from_slice(&col);
        }
    }
    let blk = |a: usize, b: usize| {
        let mut c = vec![0.0; nc * nc];
        for i in 0..nc {
            for j in 0..nc {
                c[i * nc + j] = (0..m).map(|q| rows[a][(i, q)] * kinv_ct[b][j * m + q]).sum();
            }
        }
        c
    };
    [[blk(0, 0), blk(0, 1)], [blk(1, 0), blk(1, 1)]]
}

/// Linear penalty complementarity `F = k max(0, g − N F)` by Newton on the active set
/// (solve `(I + k N_AA) F_A = k g_A`, update the set from the sign of the overlap).
fn penalty_solve(nmat: &[f64], g: &[f64], k: f64) -> Vec<f64> {
    let nc = g.len();
    let mut active: Vec<bool> = g.iter().map(|&x| x > 0.0).collect();
    let mut f = vec![0.0; nc];
    for _ in 0..200 {
        let idx: Vec<usize> = (0..nc).filter(|&i| active[i]).collect();
        let na = idx.len();
        let mut a = vec![0.0; na * na];
        let mut b = vec![0.0; na];
        for (p, &i) in idx.iter().enumerate() {
            for (q, &j) in idx.iter().enumerate() {
                a[p * na + q] = k * nmat[i * nc + j] + if p == q { 1.0 } else { 0.0 };
            }
            b[p] = k * g[i];
        }
        gauss(a, na, &mut b);
        f.iter_mut().for_each(|v| *v = 0.0);
        for (p, &i) in idx.iter().enumerate() {
            f[i] = b[p];
        }
        let new: Vec<bool> = (0..nc).map(|i| g[i] - (0..nc).map(|j| nmat[i * nc + j] * f[j]).sum::<f64>() > 0.0).collect();
        if new == active {
            return f;
        }
        active = new;
    }
    panic!("the active set did not settle");
}

/// The static contact at hub position `s_hub` along the road's normals, done here:
/// footprint-average heights (the road stage's), normals from their central difference over
/// the footprint (the documented tangent plane), gaps `(h − h_hub − Y) n_y`, and the penalty
/// solve with the compliance `c`. Returns the normal forces and the resultant (Fx, Fz) on the
/// tyre (= on the hub in a static state), e1 x and y.
fn static_cleat(sim: &Simulation, c: &[[Vec<f64>; 2]; 2], s_hub: f64) -> (Vec<f64>, f64, f64) {
    let nc = sim.points.len();
    let hl = 0.5 * sim.points.spacing_m;
    let hd = hl.max(0.5 * sim.road.spacing_m());
    let h = |s: f64| sim.road.footprint_height_m(s, 0.0, hl, 0.0, FootprintMode::Average);
    let hub = sim.statics.hub_height_m;
    let mut n = vec![[0.0; 2]; nc];
    let mut g = vec![0.0; nc];
    for i in 0..nc {
        let s = s_hub + sim.points.x_m[i];
        let a = (h(s + hd) - h(s - hd)) / (2.0 * hd);
        let len = (1.0 + a * a).sqrt();
        n[i] = [-a / len, 1.0 / len];
        g[i] = (h(s) - hub - sim.points.y_m[i]) * n[i][1];
    }
    let mut nmat = vec![0.0; nc * nc];
    for i in 0..nc {
        for j in 0..nc {
            let mut v = 0.0;
            for a in 0..2 {
                for b in 0..2 {
                    v += n[i][a] * c[a][b][i * nc + j] * n[j][b];
                }
            }
            nmat[i * nc + j] = v;
        }
    }
    let f = penalty_solve(&nmat, &g, sim.law.stiffness);
    let fx = (0..nc).map(|i| f[i] * n[i][0]).sum();
    let fz = (0..nc).map(|i| f[i] * n[i][1]).sum();
    (f, fx, fz)
}

/// One quasi-static cleat run compared with the static solve at nine positions of the cleat
/// in the patch: the worst |ΔFx|, |ΔFz| of the hub force (momentum balance; the rim reactions
/// printed beside), and the worst difference of one point's contact force.
fn cleat_against_static(kmh: f64) -> (f64, f64, f64, f64) {
    let sp = format!("speed_kmh={kmh}");
    let du = format!("duration_s={}", 1.25 / kmh);
    let sim = util::default_sim(&[&sp, &cleat_road(), "road_start_m=1.8", &du, "contact.normal=\"road\""]);
    let out = sim.run(None, |_| {}).unwrap();
    let nc = sim.points.len();
    let c = modal_static_compliance(&sim);
    let crot = rotating_static_compliance(&sim);
    // The start: the run's preload (vertical, level road) against this solve there.
    let (_, _, fz0) = static_cleat(&sim, &c, sim.s0_m);
    assert!((fz0 - sim.statics.total_n).abs() < 1e-3 * sim.statics.total_n, "preload {} N vs static solve {fz0} N", sim.statics.total_n);
    let v = sim.speed_m_per_s;
    let (mut dfx, mut dfz, mut dpt, mut fzs) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    // The cleat's leading edge (road s = 2.0 m) at x_edge in the hub frame: from entering the
    // patch (≈ +0.1 m) to leaving it.
    for x_edge in [0.09, 0.06, 0.03, 0.01, 0.0, -0.01, -0.03, -0.06, -0.09] {
        let n = ((2.0 - x_edge - sim.s0_m) / v / sim.dt_s).round() as usize;
        let r: &HubRecord = &out.records[n - 1];
        assert!((r.t_s - n as f64 * sim.dt_s).abs() < 1e-9);
        let s_hub = sim.s0_m + v * r.t_s;
        let (fs, fx, fz) = static_cleat(&sim, &c, s_hub);
        let (_, fxr, fzr) = static_cleat(&sim, &crot, s_hub);
        let fr = &out.forces[(n - 1) * nc..n * nc];
        let d = fs.iter().zip(fr).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        eprintln!(
            "{kmh} km/h, cleat edge at x = {x_edge:+.3} m: Fx run {:.2} (rim {:.2}) vs static {fx:.2} N (with K(Ω) {fxr:.2}); Fz run {:.2} (rim {:.2}) vs static {fz:.2} N (K(Ω) {fzr:.2}); points: max |ΔF| {d:.2} N",
            r.fx_momentum_n, r.wrench[0], r.fz_momentum_n, r.wrench[2]
        );
        dfx = dfx.max((r.fx_momentum_n - fx).abs());
        dfz = dfz.max((r.fz_momentum_n - fz).abs());
        dpt = dpt.max(d);
        fzs = fzs.max(fz);
    }
    (dfx, dfz, dpt, fzs)
}

/// **Quasi-static limit.** At walking pace over the 10 × 20 mm cleat, frictionless, along the
/// road's normals, the rolling run's hub force and its contact force at every point equal, at
/// each position of the cleat in the patch, a static contact solve done here: the modal base's
/// static compliance `Σ_k φ_k φ_kᵀ/ω_k²` at the points (x and y), the road's footprint heights
/// and the tangent-plane normals from their central difference, `F = k max(0, δ)` with
/// `δ = (h − h_hub − Y) n_y − n·u`, `u = C f`, by an active-set Newton.
///
/// What separates them is the run's own dynamics, first order in v: the damping forces of the
/// material passing the deformed cleat region (α_R = 750 s⁻¹ mass-proportional: α M v ∂u/∂s,
/// about α · 0.1 kg · v · 0.5 ≈ 10 N at 1 km/h), inertia being second order (M v² ∂²u/∂s² ≈ 1 N).
/// Lighter damping does worse, not better: the lowest mode (the belt turning on its
/// foundation, 144 Hz, which carries Fx) then rings after each point enters or leaves contact
/// (α = 30 s⁻¹: ζ = 1.7 %, |ΔFx| 170 N at 1 km/h, growing as v²), so the tyre's own damping is
/// kept. Asserted: at 1 km/h |ΔFz| < 0.5 % of Fz and |ΔFx| < 1 % of Fz (the ~10 N viscous scale
/// with a factor of safety; measured 6.6 and 16.8 N), and at 0.5 km/h the differences fall
/// to less than 0.7 of those (linear in v: 0.5; a static mismatch would stay at 1).
#[test]
fn at_walking_pace_the_cleat_run_is_the_static_contact_solve_at_each_position() {
    let t0 = std::time::Instant::now();
    let (fx1, fz1, pt1, fz) = cleat_against_static(1.0);
    let (fx2, fz2, pt2, _) = cleat_against_static(0.5);
    eprintln!(
        "worst difference, 1 km/h: Fx {fx1:.2} N, Fz {fz1:.2} N, one point {pt1:.2} N; 0.5 km/h: Fx {fx2:.2} N, Fz {fz2:.2} N, one point {pt2:.2} N (ratios {:.2}, {:.2}, {:.2}); Fz up to {fz:.0} N; {:.1} s",
        fx2 / fx1,
        fz2 / fz1,
        pt2 / pt1,
        t0.elapsed().as_secs_f64()
    );
    assert!(fz1 < 0.005 * fz, "1 km/h: |Fz run − static| up to {fz1} N, expected < {} N", 0.005 * fz);
    assert!(fx1 < 0.01 * fz, "1 km/h: |Fx run − static| up to {fx1} N, expected < {} N", 0.01 * fz);
    assert!(fx2 < 0.7 * fx1 && fz2 < 0.7 * fz1 && pt2 < 0.7 * pt1, "halving the speed did not shrink the difference: Fx {fx1} → {fx2} N, Fz {fz1} → {fz2} N, points {pt1} → {pt2} N");
}

/// One steady run at 30 km/h on a level road, μ = 1, spin Ω = −(1 + κ) v / r.
struct Steady {
    fx: f64,
    fz: f64,
    length_m: f64,
    /// Normal and tangential (longitudinal) forces per point at the last step.
    fn_last: Vec<f64>,
    ft_last: Vec<f64>,
}

/// 0.4 s: the shear builds up with the relaxation length σ = C_κ/k_cx of the brush on this
/// soft carcass (about 0.7 m, 0.09 s at 30 km/h), so 0.08 s is far from steady; averaged over
/// the last 0.05 s, checked against the 0.05 s before (to `drift_of_fz` × Fz). The slope's
/// runs take 0.6 s ([`steady_for`]): the belt's creep against the rim (τ ≈ 75 ms) left the
/// κ = −2 % run drifting by 7 N at 0.4 s.
fn steady_at(kappa: f64, drift_of_fz: f64) -> Steady {
    steady_for(kappa, drift_of_fz, 0.4)
}

/// [`steady_at`] over a run of `duration_s`.
fn steady_for(kappa: f64, drift_of_fz: f64, duration_s: f64) -> Steady {
    let v = 30.0 / 3.6;
    let r0 = util::default_sim(&["duration_s=0.001"]).base.rolling_radius_m;
    let spin = format!("wheel.spin_rad_per_s={:e}", -(1.0 + kappa) * v / r0);
    let duration = format!("duration_s={duration_s}");
    let sim = util::default_sim(&["speed_kmh=30", FLAT, &duration, &spin, "contact.friction.mu=1.0", "sample_rate_hz=10000"]);
    let out = sim.run(None, |_| {}).unwrap();
    let nc = sim.points.len();
    let r = &out.records;
    let w = r.len() / 8;
    let mean = |x: &[HubRecord], f: &dyn Fn(&HubRecord) -> f64| x.iter().map(f).sum::<f64>() / x.len() as f64;
    let last = &r[r.len() - w..];
    let prev = &r[r.len() - 2 * w..r.len() - w];
    let (fx, fx_prev) = (mean(last, &|x| x.wrench[0]), mean(prev, &|x| x.wrench[0]));
    let fz = mean(last, &|x| x.wrench[2]);
    eprintln!("κ = {kappa:+.5}: Fx {fx:.1} N (0.05 s before: {fx_prev:.1}), Fz {fz:.1} N");
    assert!((fx - fx_prev).abs() < drift_of_fz * fz, "κ = {kappa}: not steady: Fx {fx_prev} → {fx} N");
    Steady {
        fx,
        fz,
        length_m: mean(last, &|x| x.contact_length_m),
        fn_last: out.forces[out.forces.len() - nc..].to_vec(),
        ft_last: out.shear[out.shear.len() - nc..].to_vec(),
    }
}

/// **Slip stiffness.** The slope dFx/dκ of the rolling run (30 km/h, μ = 1, level road, spin
/// Ω = −(1 + κ) v / r prescribed), by a central difference of two steady runs about the
/// free-rolling spin, against the brush model on this tyre's tread and carcass.
///
/// Brush (rigid carcass): a tread element entering the patch at its leading edge with no
/// deflection and sticking is deflected, at arc distance d behind the edge, by
/// `q = −κ d / (1 + κ)²` per unit change of κ (the road moves `r Δθ / (1 + κ)` while the
/// material travels one spacing `Δθ`), so with the tread stiffness per unit length
/// `c_p = k_t / (r Δθ)` (k_t per point, r Δθ the points' arc spacing) and the patch length 2a,
/// `C_κ = ∫₀^{2a} c_p d dd = 2 c_p a²` (Pacejka's brush slip stiffness).
///
/// Carcass: the steady state in the Eulerian frame is the static problem with K(Ω), so the
/// points move by `u = H(0, Ω) f` (computed here from the rotating model's K(Ω)). Between a
/// point i and its upstream neighbour j the element's deflection grows by the road's travel
/// and the carcass's displacement difference, `δq_i = δq_j − δκ Δs_ij/(1 + κ)² + δu_x,i − δu_x,j`
/// (`δq = 0` entering the patch); a sticking element gives `δF_t = −k_t δq`, a sliding one
/// `δF_t = μ δF_n` along its sliding direction; `δF_n = −k_n δu_y` (level road). One linear
/// system, solved here, on the free-rolling run's patch with the stick/slip state of the last
/// step of each run of the difference (the same set in both, or the range between the two
/// sets' slopes, which bounds the secant where a point switches within ±δκ). A
/// *uniform* carcass shift (the belt turning on its foundation) cancels in `u_x,i − u_x,j`: in
/// the steady state the carcass's compliance to a uniform longitudinal load is not in series
/// with the brush — it sets the relaxation length `σ = C_κ / k_cx` instead (printed, with the
/// series formula `1/(1/C + 1/(k_cx a))` for comparison). Only the carcass's deformation
/// within the patch, and the sliding, lower the slope.
///
/// Approximations: linear about the operating point with the stick/slip sets held (a set
/// changing within ±δκ), and the steady state: the two runs of the difference are steady to
/// 5e-4 Fz (1.8 N), which bounds the slope's error by 2 × 1.8 N / 2δκ = 1.7 % of it. The
/// tolerance, 5 %, leaves room for a point switching between stick and slip within ±δκ.
/// Measured (ring, 3.5 kN, 10 kHz, midpoint brush, 2026-12-21): κ0 = −1.133 %, 7 of 18 points
/// sliding in both runs, slope 2.567e5 N against 2.665e5 / 2.661e5 N (−3.6 %); at 20 and 40 kHz
/// 2.575e5 and 2.576e5 N (the end-of-step brush: 2.727e5, 2.655e5, 2.616e5 N, first order
/// towards the same 2.58e5 N); the rigid-carcass brush gives 1.52e6 N,
/// the compliant carcass with full stick 3.81e5 N: the carcass and the sliding, not the tread,
/// set this tyre's slope. One point more sliding lowers the estimate by about 15 %, which is why
/// the sets are taken from the runs of the difference, not from a third run.
#[test]
fn the_slip_stiffness_is_the_brush_model_on_the_compliant_carcass() {
    let t0 = std::time::Instant::now();
    let sim = util::default_sim(&["speed_kmh=30", FLAT, "duration_s=0.001", "contact.friction.mu=1.0"]);
    let nc = sim.points.len();
    let mu = 1.0;
    let kt = sim.scenario.contact.friction.tread_stiffness_n_per_m;
    let kn = sim.law.stiffness;
    let (theta, _) = sim.points.angles_and_lines(&sim.base);
    let rad: Vec<f64> = sim.points.nodes.iter().map(|&n| sim.base.nodes_undeformed[n][0].hypot(sim.base.nodes_undeformed[n][1])).collect();
    // κ = 0 (for the record): near saturation, still creeping up by 0.4 %.
    let s0 = steady_at(0.0, 1.0);
    // Free rolling: secant iterations from a bracket below κ = 0 (driving saturates at κ = 0).
    let (mut ka, mut sa) = (-0.02, steady_for(-0.02, 2e-3, 0.6));
    let (mut kb, mut sb) = (-0.01, steady_for(-0.01, 2e-3, 0.6));
    for _ in 0..3 {
        if sb.fx.abs() < 0.01 * sb.fz {
            break;
        }
        let kc = kb - sb.fx * (kb - ka) / (sb.fx - sa.fx);
        (ka, sa) = (kb, sb);
        (kb, sb) = (kc, steady_at(kc, 2e-3));
    }
    let _ = (ka, sa);
    let (kappa0, free) = (kb, sb);
    let dk = 5e-4;
    let sp = steady_for(kappa0 + dk, 5e-4, 0.6);
    let sm = steady_for(kappa0 - dk, 5e-4, 0.6);
    let slope = (sp.fx - sm.fx) / (2.0 * dk);
    eprintln!("steady: Fx(κ=0) {:.1} N of μFz {:.1} N; free rolling κ0 = {kappa0:.5} (Fx {:.1} N); Fx(κ0 ± {dk}) {:.1} / {:.1} N", s0.fx, s0.fz, free.fx, sp.fx, sm.fx);
    // Independent estimates on the free-rolling patch.
    let act: Vec<usize> = (0..nc).filter(|&i| free.fn_last[i] > 0.0).collect();
    let lead = act.last().unwrap() + 1;
    assert!(lead < nc, "the patch reaches the window's leading point");
    let na = act.len();
    let ds = sim.base.rolling_radius_m * (theta[1] - theta[0]);
    let a = 0.5 * free.length_m;
    let g = (1.0 + kappa0).powi(2);
    let c_brush = 2.0 * (kt / ds) * a * a / g;
    // The sliding points of a run's last step, over the free-rolling patch.
    let sliding = |st: &Steady| -> Vec<bool> { act.iter().map(|&i| st.ft_last[i].abs() >= mu * st.fn_last[i] * (1.0 - 1e-9)).collect() };
    let c = rotating_static_compliance(&sim);
    // Unknowns [δF_t (na); δF_n (na)] per unit δκ; point p = act[p], upstream neighbour i + 1.
    let linear = |carcass: bool, slipping: Option<&Steady>| -> f64 {
        let slide = slipping.map(sliding);
        let n = 2 * na;
        let mut m = vec![0.0; n * n];
        let mut b = vec![0.0; n];
        let cc = |x: usize, y: usize, i: usize, j: usize| if carcass { c[x][y][i * nc + j] } else { 0.0 };
        for (p, &i) in act.iter().enumerate() {
            let j = i + 1;
            m[(na + p) * n + na + p] += 1.0;
            for (q, &jj) in act.iter().enumerate() {
                m[(na + p) * n + q] += kn * cc(1, 0, i, jj);
                m[(na + p) * n + na + q] += kn * cc(1, 1, i, jj);
            }
            m[p * n + p] += 1.0;
            if let (Some(st), Some(true)) = (slipping, slide.as_ref().map(|s| s[p])) {
                m[p * n + na + p] -= mu * st.ft_last[i].signum();
                continue;
            }
            if p + 1 < na {
                m[p * n + p + 1] -= 1.0;
            }
            b[p] = kt * rad[i] * (theta[j] - theta[i]) / g;
            for (q, &jj) in act.iter().enumerate() {
                m[p * n + q] += kt * (cc(0, 0, i, jj) - cc(0, 0, j, jj));
                m[p * n + na + q] += kt * (cc(0, 1, i, jj) - cc(0, 1, j, jj));
            }
        }
        gauss(m, n, &mut b);
        b[..na].iter().sum()
    };
    let c_points = linear(false, None);
    let c_stick = linear(true, None);
    // The linear model holds a stick/slip set. Where a point switches between the runs at
    // κ0 − δκ and κ0 + δκ, Fx(κ) is piecewise linear between them and the secant lies
    // between the slopes of the two sets: the estimate is that range.
    let (set_m, set_p) = (sliding(&sm), sliding(&sp));
    let (c_m, c_p) = (linear(true, Some(&sm)), linear(true, Some(&sp)));
    let (c_lo, c_hi) = (c_m.min(c_p), c_m.max(c_p));
    let c_model = 0.5 * (c_lo + c_hi);
    let count = |s: &[bool]| s.iter().filter(|&&x| x).count();
    let sum_cxx: f64 = act.iter().flat_map(|&i| act.iter().map(move |&j| (i, j))).map(|(i, j)| c[0][0][i * nc + j]).sum();
    let k_cx = (na * na) as f64 / sum_cxx;
    let c_series = 1.0 / (1.0 / c_brush + 1.0 / (k_cx * a));
    eprintln!(
        "slip stiffness: run {slope:.0} N; brush 2c_p a² {c_brush:.0} N (2a = {:.4} m, {na} points, {} / {} sliding at κ0 ∓ δκ), on the points {c_points:.0} N, with the carcass (all stick) {c_stick:.0} N, with the carcass and the sliding points {c_m:.0} / {c_p:.0} N; ratio run / their mean {:.4}; series 1/(1/C + 1/(k_cx a)) {c_series:.0} N (k_cx {k_cx:.3e} N/m, relaxation length σ = C/k_cx {:.3} m); {:.1} s",
        free.length_m,
        count(&set_m),
        count(&set_p),
        slope / c_model,
        c_model / k_cx,
        t0.elapsed().as_secs_f64()
    );
    assert!(
        slope > 0.95 * c_lo && slope < 1.05 * c_hi,
        "slip stiffness: got {slope:.0} N, expected {c_lo:.0}…{c_hi:.0} N (the brush on the compliant carcass, the sliding points of the runs at κ0 ∓ δκ held) to 5 %"
    );
}

/// **Cleat 10 × 20 mm at 30 km/h** (3.5 kN, road normals, μ = 1, free rolling): the
/// peak-to-peak Fx and Fz of the hub force over the passage. A measurement: asserted are only
/// a finished, finite run, free rolling before the cleat, and a longitudinal response
/// comparable with the vertical one.
///
/// Free rolling is the prescribed spin Ω = −(1 + κ0) v / r with κ0 = −1.117 %, the steady
/// free-rolling slip found by the slip-stiffness test above (Fx = 0 on the level road): −v/r
/// with the unloaded radius drives this tyre at 99 % of μFz once the shear has built up. The
/// brush's shear takes ~0.2 s (σ/v) to build up from the frictionless preload, so 1.5 m of
/// level road come first.
#[test]
fn the_cleat_at_30_kmh_gives_a_longitudinal_peak_to_peak_comparable_with_the_vertical() {
    let t0 = std::time::Instant::now();
    let v = 30.0 / 3.6;
    let r0 = util::default_sim(&["duration_s=0.001"]).base.rolling_radius_m;
    let spin = format!("wheel.spin_rad_per_s={:e}", -(1.0 - 0.01117) * v / r0);
    let sim = util::default_sim(&["speed_kmh=30", &cleat_road(), "road_start_m=0.3", "duration_s=0.24", "contact.normal=\"road\"", "contact.friction.mu=1.0", &spin]);
    let all = util::records(&sim);
    assert_eq!(all.len(), sim.n_steps, "the run stopped early");
    let s_hub = |x: &HubRecord| sim.s0_m + sim.speed_m_per_s * x.t_s;
    // The passage: from the cleat 0.2 m ahead of the hub (outside the ±0.18 m window) to
    // 0.25 m behind it (the patch ends near −0.1 m).
    let r: Vec<&HubRecord> = all.iter().filter(|x| s_hub(x) >= 1.8 && s_hub(x) <= 2.25).collect();
    let before: Vec<f64> = all.iter().filter(|x| s_hub(x) >= 1.7 && s_hub(x) < 1.8).map(|x| x.wrench[0]).collect();
    let (blo, bhi) = before.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    eprintln!("before the cleat (level road): Fx {blo:.1} .. {bhi:.1} N");
    let fz_static = sim.statics.total_n;
    assert!(blo.abs().max(bhi.abs()) < 0.02 * fz_static, "not free rolling before the cleat: Fx {blo:.1} .. {bhi:.1} N");
    let pp = |k: usize| {
        let (lo, hi) = r.iter().map(|x| x.wrench[k]).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        (hi - lo, lo, hi)
    };
    let (fx_pp, fx_lo, fx_hi) = pp(0);
    let (fz_pp, fz_lo, fz_hi) = pp(2);
    eprintln!(
        "cleat 10 × 20 mm, 30 km/h: Fx p-p {fx_pp:.1} N ({fx_lo:.1} .. {fx_hi:.1}), Fz p-p {fz_pp:.1} N ({fz_lo:.1} .. {fz_hi:.1}), ratio {:.3}; {} steps, {:.1} s",
        fx_pp / fz_pp,
        r.len(),
        t0.elapsed().as_secs_f64()
    );
    assert!(fx_pp.is_finite() && fz_pp.is_finite() && fz_pp > 0.0);
    assert!(fx_pp > 0.3 * fz_pp, "Fx p-p {fx_pp} N vs Fz p-p {fz_pp} N");
}
