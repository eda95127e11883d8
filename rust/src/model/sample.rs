//! The kernel's hot loop: a block of samples at a time, the geometry of each (branch-free),
//! the strip loop for the block, the forces finished from the strip sums.
use super::*;
use crate::wing::{self, Geom, GeomK, LoadK, StripSums};
use std::ops::Range;

/// Reusable buffers of [`run_in`]: the strip loop's scratch and the per-sample sines and
/// cosines of the five angles. One per thread in a batch, so that neither the sample loop nor
/// the items allocate.
#[derive(Debug, Clone)]
pub struct Workspace {
    pub(super) sc: aero::Scratch,
    pub(super) n_padded: usize,
    pub(super) tb: Tables,
}

/// The per-sample sines and cosines of the five angles and the body's angle of attack, filled
/// once per evaluation and read by every part of its sample loop.
#[derive(Debug, Clone, Default)]
pub(super) struct Tables {
    /// `[sin chi, cos chi, sin beta, cos beta, sin phi, cos phi, sin theta, cos theta,
    /// sin alpha, cos alpha]`, `n` samples each.
    pub(super) trig: Vec<f64>,
    /// The body's angle of attack `chi_e` at every sample (`power::body_angle_of_attack`).
    pub(super) chi_e: Vec<f64>,
}

impl Workspace {
    pub fn new(moth: &Moth) -> Self {
        Workspace {
            sc: aero::Scratch::new(&moth.strips),
            n_padded: moth.strips.n_padded,
            tb: Tables::default(),
        }
    }

    /// Size the buffers for `moth` and `st`, and fill the sines and cosines.
    pub(super) fn prepare(&mut self, moth: &Moth, st: &States) {
        if self.n_padded != moth.strips.n_padded {
            *self = Workspace::new(moth);
        }
        let n = st.n;
        let tb = &mut self.tb;
        tb.trig.resize(N_TRIG * n, 0.0);
        for (k, var) in [CHI, BETA, PHI, THETA, ALPHA].into_iter().enumerate() {
            let (s, c) = tb.trig[2 * k * n..(2 * k + 2) * n].split_at_mut(n);
            crate::frames::sin_cos_slice(st.get(var, 0), s, c);
        }
        tb.chi_e.resize(n, 0.0);
        crate::frames::atan2_slice(st.get(W, 0), st.get(U, 0), &mut tb.chi_e);
        for (ce, chi) in tb.chi_e.iter_mut().zip(st.get(CHI, 0)) {
            *ce = power::reflect_body_angle(chi + *ce);
        }
    }
}

pub(super) use crate::wing::N_TRIG;

/// The fast strip loop's inputs of one sample: the [`aero::PlateFlow`] of `V = A + B r`
/// (`b0, b1, n0, n1, y0`; `y1 = B . y = 0`) and the profile offset `V_r - V = A_r - A` in the
/// plate's basis (`B_r = B = b_full`).
#[inline(always)]
pub(super) fn flow_of(k: &Kc, g: &Geom<f64>) -> [f64; N_FLOW] {
    let p = g.plate();
    let f = aero::PlateFlow::new(g.a.into(), g.b_full.into(), &p);
    let d = wing::profile_flow(g, k.v_ind) - g.a;
    [f.b0, f.b1, f.n0, f.n1, f.y0, d.x * p.bx + d.z * p.bz, d.x * p.nx + d.z * p.nz, d.y]
}

pub(super) const N_FLOW: usize = aero::N_LANE_FLOW;

/// The strip loop's 11 force sums ([`aero::Sums`], in field order) and 3 profile sums.
pub(super) const N_SUMS: usize = wing::N_SUMS;
const _: () = assert!(aero::N_LANE_SUMS == N_SUMS);

/// The strip sums of a block's samples `i0..i0 + m`, one column each: on the polars of the SI
/// the strip loop for the whole block ([`aero::strip_sums_lanes`]), from the flows `fl`
/// ([`flow_of`]; columns past `m` hold valid numbers, whose sums are not used); otherwise the
/// general loops, a sample at a time, from its [`Geom`] (`g(j)`).
#[inline(always)]
pub(super) fn block_sums(
    cx: &Ctx, kc: &Kc, i0: usize, m: usize, fl: &[[f64; BLK]; N_FLOW],
    g: impl Fn(usize) -> Geom<f64>, sc: &mut aero::Scratch,
) -> [[f64; BLK]; N_SUMS] {
    let tab = &cx.moth.strips;
    if cx.fast {
        let k_l = std::array::from_fn(|j| cx.k_l_at(i0 + j.min(m - 1)));
        return aero::strip_sums_lanes(tab, fl, &k_l, cx.k_d, cx.profile());
    }
    let mut sm = [[0.0; BLK]; N_SUMS];
    let mut strips = PolarSums { tab, aero: &cx.o.aero, k_d: cx.k_d, sc };
    for j in 0..m {
        let col = strips.sums(&g(j), cx.k_l_at(i0 + j), kc.v_ind, cx.profile());
        for (row, v) in sm.iter_mut().zip(col) {
            row[j] = v;
        }
    }
    sm
}

/// The strip sums of one sample on any polars ([`aero::strip_sums_polar`],
/// [`aero::profile_sums`]): the kernel's general path, a sample at a time.
pub(super) struct PolarSums<'a> {
    pub(super) tab: &'a crate::strips::StripTable,
    pub(super) aero: &'a Aero,
    pub(super) k_d: f64,
    pub(super) sc: &'a mut aero::Scratch,
}

impl StripSums<f64> for PolarSums<'_> {
    #[inline(always)]
    fn sums(&mut self, g: &Geom<f64>, k_l: f64, v_ind: f64, profile: bool) -> [f64; N_SUMS] {
        let (a, b) = (g.a.into(), g.b_full.into());
        let s =
            aero::strip_sums_polar(self.tab, a, b, &g.plate(), self.aero, k_l, self.k_d, self.sc);
        let pro = if profile {
            let ar = wing::profile_flow(g, v_ind);
            aero::profile_sums(self.tab, ar.into(), b, self.sc)
        } else {
            (0.0, 0.0, 0.0)
        };
        s.row([pro.0, pro.1, pro.2])
    }
}

/// The second half of a time step: the strip sums `sm` ([`block_sums`], one column) combined
/// with the sample's [`Geom`] `g` into both wings' loads by the mirror rule ([`wing::loads`]),
/// with `|V|` at `r2` and the body's drag (`chi_e` its angle of attack). Branch-free, as
/// [`wing::geom`].
#[inline(always)]
pub(super) fn finish(
    k: &Kc, s: &State, tr: &[f64; N_TRIG], chi_e: f64, g: &Geom<f64>, sm: &[f64; N_SUMS],
) -> SampleOut {
    let w = wing::loads(&k.load, s, g, sm, k.v_ind, k.profile);
    // Both wings, body frame: (2 r0 . f, 0, 2 r2 . f) and (0, 2 r1 . m, 0).
    let (r0, r1, r2) = (g.r0, g.r1, g.r2);
    let both_f = |f: V3| V3::new(2.0 * r0.dot(&f), 0.0, 2.0 * r2.dot(&f));
    let both_m = |m: V3| V3::new(0.0, 2.0 * r1.dot(&m), 0.0);
    // |V| and angle of attack at r2 (full airflow).
    let v_r2 = w.v2.norm();
    let cos_r2 = (-g.b_w.dot(&w.v2) / v_r2).clamp(-1.0, 1.0);
    let cos_alpha_e_r2 = if v_r2 > 0.0 { cos_r2 } else { 1.0 };
    // Parasite [41]-[46].
    let cos_chi_e = power::cos_body_angle_of_attack(tr[0], tr[1], s.u, s.w);
    let f_body =
        V3::from(power::body_drag_with_cos(k.rho, chi_e, cos_chi_e, k.length, k.width, s.u, s.w));
    let p_par = -(f_body.x * s.u + f_body.z * s.w);
    SampleOut {
        f_tra: both_f(w.f[0]),
        f_rot: both_f(w.f[1]),
        f_adm: both_f(w.f[2]),
        m_tra: both_m(w.m[0]),
        m_rot: both_m(w.m[1]),
        m_adm: both_m(w.m[2]),
        f_inr: both_f(w.f_inr),
        p_inr: 2.0 * w.p_inr,
        p_pro_unit: w.p_pro_unit,
        f_pro_z_unit: w.f_pro_z_unit,
        p_par,
        f_body,
        chi_e,
        v_r2,
        cos_alpha_e_r2,
    }
}

/// The constants the vectorised passes read, copied out of [`Ctx`], the moth and the options
/// into one flat value (loop-invariant loads the compiler hoists; the options as flags).
#[derive(Clone, Copy)]
pub(super) struct Kc {
    pub(super) geom: GeomK<f64>,
    pub(super) load: LoadK,
    /// The induced speed where the profile sums are taken, else 0.
    pub(super) v_ind: f64,
    pub(super) profile: bool,
    pub(super) rho: f64,
    pub(super) length: f64,
    pub(super) width: f64,
}

impl Kc {
    pub(super) fn new(cx: &Ctx) -> Self {
        let bd = &cx.moth.body;
        Kc {
            geom: GeomK {
                hinge_x: bd.hinge_x,
                hinge_z: bd.hinge_z,
                sc_br: cx.sc_br,
                span_removed: cx.o.spanwise == Spanwise::Removed,
                planar: cx.o.pitch_rate == PitchRate::Planar,
            },
            load: load_k(cx),
            v_ind: if cx.profile() { cx.v_ind.unwrap_or(0.0) } else { 0.0 },
            profile: cx.profile(),
            rho: cx.c.rho,
            length: bd.length,
            width: cx.width,
        }
    }
}

/// The [`LoadK`] of an evaluation.
pub(super) fn load_k(cx: &Ctx) -> LoadK {
    LoadK::new(&cx.moth.strips, &cx.o.aero, cx.o.added_mass, cx.moth.body.wing_mass, cx.c.rho)
}

/// The sums over the samples of [`run_in`].
#[derive(Default)]
pub(super) struct Acc {
    pub(super) m: Summary,
    pub(super) pro: f64,
    pub(super) fz: f64,
    pub(super) vbar: f64,
}

impl Acc {
    /// The sums of two parts of the samples, this one's first.
    pub(super) fn merge(mut self, o: &Acc) -> Acc {
        let (m, p) = (&mut self.m, &o.m);
        m.f_tra += p.f_tra;
        m.f_rot += p.f_rot;
        m.f_adm += p.f_adm;
        m.m_tra += p.m_tra;
        m.m_rot += p.m_rot;
        m.m_adm += p.m_adm;
        m.f_inr += p.f_inr;
        m.p_inr += p.p_inr;
        m.p_inr_abs += p.p_inr_abs;
        m.p_par += p.p_par;
        m.f_body += p.f_body;
        self.pro += o.pro;
        self.fz += o.fz;
        self.vbar += o.vbar;
        self
    }

    /// Add one sample's output (in sample order: the means' summation order is fixed).
    #[inline(always)]
    fn add(&mut self, out: &SampleOut) {
        let m = &mut self.m;
        m.f_tra += out.f_tra;
        m.f_rot += out.f_rot;
        m.f_adm += out.f_adm;
        m.m_tra += out.m_tra;
        m.m_rot += out.m_rot;
        m.m_adm += out.m_adm;
        m.f_inr += out.f_inr;
        m.p_inr += out.p_inr;
        m.p_inr_abs += out.p_inr.abs();
        m.p_par += out.p_par;
        m.f_body += out.f_body;
        self.pro += out.p_pro_unit;
        self.fz += out.f_pro_z_unit;
        self.vbar += out.v_r2;
    }
}

/// Samples per block of the sample loop: the AVX-512 vector width.
pub(super) const BLK: usize = aero::SAMPLE_LANES;

/// The rows of a block's inputs: the 21 state series (`var * 3 + deriv`), the 10 sines and
/// cosines ([`Workspace`]) and `chi_e`.
pub(super) const N_IN: usize = 3 * N_VARS + N_TRIG + 1;

/// The inputs of samples `i0..i0 + m` into the first `m` columns of `x` (the other columns keep
/// what they held: valid numbers, whose results are not used).
#[inline(always)]
pub(super) fn load_block(
    st: &States, tb: &Tables, i0: usize, m: usize, x: &mut [[f64; BLK]; N_IN],
) {
    let n = st.n;
    let rows = (0..3 * N_VARS).map(|k| &st.data[k * n..(k + 1) * n]);
    let rows =
        rows.chain((0..N_TRIG).map(|k| &tb.trig[k * n..(k + 1) * n])).chain([&tb.chi_e[..n]]);
    for (xr, src) in x.iter_mut().zip(rows) {
        if m == BLK {
            // Element by element: vector moves (a slice copy here became a memcpy call).
            let s = &src[i0..i0 + BLK];
            *xr = std::array::from_fn(|c| s[c]);
        } else {
            xr[..m].copy_from_slice(&src[i0..i0 + m]);
        }
    }
}

/// Column `j` of a block's inputs: the state, its sines and cosines, `chi_e`.
#[inline(always)]
pub(super) fn sample_at(x: &[[f64; BLK]; N_IN], j: usize) -> (State, [f64; N_TRIG], f64) {
    let s = State::from_rows(|row| x[row][j]);
    let tr = std::array::from_fn(|k| x[3 * N_VARS + k][j]);
    (s, tr, x[N_IN - 1][j])
}

/// A block's outputs, one row per scalar of [`SampleOut`] that can be nonzero.
pub(super) const N_OUT: usize = 22;

#[inline(always)]
pub(super) fn store_out(o: &mut [[f64; BLK]; N_OUT], j: usize, v: &SampleOut) {
    let vals = [
        v.f_tra.x,
        v.f_tra.z,
        v.f_rot.x,
        v.f_rot.z,
        v.f_adm.x,
        v.f_adm.z,
        v.m_tra.y,
        v.m_rot.y,
        v.m_adm.y,
        v.f_inr.x,
        v.f_inr.z,
        v.p_inr,
        v.p_pro_unit,
        v.f_pro_z_unit,
        v.p_par,
        v.f_body.x,
        v.f_body.y,
        v.f_body.z,
        v.chi_e,
        v.v_r2,
        v.cos_alpha_e_r2,
        0.0,
    ];
    for (row, x) in o.iter_mut().zip(vals) {
        row[j] = x;
    }
}

#[inline(always)]
pub(super) fn load_out(o: &[[f64; BLK]; N_OUT], j: usize) -> SampleOut {
    let x = |k: usize| o[k][j];
    let xz = |k: usize| V3::new(x(k), 0.0, x(k + 1));
    let y = |k: usize| V3::new(0.0, x(k), 0.0);
    SampleOut {
        f_tra: xz(0),
        f_rot: xz(2),
        f_adm: xz(4),
        m_tra: y(6),
        m_rot: y(7),
        m_adm: y(8),
        f_inr: xz(9),
        p_inr: x(11),
        p_pro_unit: x(12),
        f_pro_z_unit: x(13),
        p_par: x(14),
        f_body: V3::new(x(15), x(16), x(17)),
        chi_e: x(18),
        v_r2: x(19),
        cos_alpha_e_r2: x(20),
    }
}

/// The sample loop over the samples `range` (its start a multiple of [`BLK`]): every step,
/// summed, and handed to `sink`.
///
/// Blocks of [`BLK`] samples, in three passes: the samples' [`Geom`] and strip-loop inputs
/// ([`flow_of`]), the strip loop for the block ([`block_sums`]), then [`Geom`] again (cheaper
/// than keeping it) and the sums combined ([`finish`]). The first and third are loops over a
/// block's columns in stack arrays, without branches or aliasing, which the compiler
/// vectorises across samples; the results are those of one sample at a time, bit for bit.
#[inline(always)]
pub(super) fn sample_loop(
    cx: &Ctx, st: &States, tb: &Tables, sc: &mut aero::Scratch, range: Range<usize>,
    sink: &mut impl FnMut(usize, &SampleOut),
) -> Acc {
    let mut acc = Acc::default();
    let kc = Kc::new(cx);
    let mut x = [[0.0; BLK]; N_IN];
    let mut fl = [[0.0; BLK]; N_FLOW];
    let mut out = [[0.0; BLK]; N_OUT];
    // The block's width, opaque to the compiler: the passes over its columns stay loops
    // (not unrolled into scalar code), which the loop vectoriser takes.
    let bw = std::hint::black_box(BLK).min(BLK);
    for i0 in range.clone().step_by(BLK) {
        let m = BLK.min(range.end - i0);
        load_block(st, tb, i0, m, &mut x);
        for j in 0..bw {
            let (s, tr, _) = sample_at(&x, j);
            for (row, v) in fl.iter_mut().zip(flow_of(&kc, &wing::geom(&kc.geom, &s, &tr, false))) {
                row[j] = v;
            }
        }
        let sm = block_sums(
            cx,
            &kc,
            i0,
            m,
            &fl,
            |j| {
                let (s, tr, _) = sample_at(&x, j);
                wing::geom(&kc.geom, &s, &tr, false)
            },
            sc,
        );
        for j in 0..bw {
            let (s, tr, chi_e) = sample_at(&x, j);
            let sums = std::array::from_fn(|k| sm[k][j]);
            let g = wing::geom(&kc.geom, &s, &tr, false);
            store_out(&mut out, j, &finish(&kc, &s, &tr, chi_e, &g, &sums));
        }
        for j in 0..m {
            let o = load_out(&out, j);
            acc.add(&o);
            sink(i0 + j, &o);
        }
    }
    acc
}

/// Where the samples are split into the two parts whose sums are added (a multiple of
/// [`BLK`], `n` itself for fewer than two blocks): the same split whether the parts run one
/// after the other or side by side, so that the means are the same bits either way.
pub(super) fn split_point(n: usize) -> usize {
    if n < 2 * BLK {
        n
    } else {
        n.div_ceil(2 * BLK) * BLK
    }
}

/// The sums of every sample of `st` ([`sample_loop`], in the two parts of [`split_point`]),
/// each sample handed to `sink` in order.
pub(super) fn sample_sums(
    cx: &Ctx, st: &States, ws: &mut Workspace, sink: &mut impl FnMut(usize, &SampleOut),
) -> Acc {
    let h = split_point(st.n);
    let (tb, sc) = (&ws.tb, &mut ws.sc);
    let first = crate::simd::run_kernel_active(SampleLoop {
        cx,
        st,
        tb,
        sc: &mut *sc,
        range: 0..h,
        sink: &mut *sink,
    });
    let second =
        crate::simd::run_kernel_active(SampleLoop { cx, st, tb, sc, range: h..st.n, sink });
    first.merge(&second)
}

/// [`sample_sums`] without a sink, its two parts side by side on rayon's pool (the same bits).
pub(super) fn sample_sums_parallel(cx: &Ctx, st: &States, ws: &mut Workspace) -> Acc {
    let h = split_point(st.n);
    let mut sc2 = ws.sc.clone();
    let (tb, sc) = (&ws.tb, &mut ws.sc);
    let part = |sc: &mut aero::Scratch, range: Range<usize>| {
        let mut none = |_: usize, _: &SampleOut| {};
        crate::simd::run_kernel_active(SampleLoop { cx, st, tb, sc, range, sink: &mut none })
    };
    let (first, second) = rayon::join(|| part(sc, 0..h), || part(&mut sc2, h..st.n));
    first.merge(&second)
}

/// [`sample_loop`]'s arguments, as the work [`crate::simd::run_kernel`] compiles per level
/// ([`crate::simd::run_kernel_active`]: AVX2's three-operand instructions, about a third fewer
/// than the baseline's for the per-sample algebra, and AVX-512's 32 registers, fewer spills).
/// The compiler does not fuse multiplies and adds on its own, so every version computes the
/// same bits.
struct SampleLoop<'a, 'b, S> {
    cx: &'a Ctx<'b>,
    st: &'a States,
    tb: &'a Tables,
    sc: &'a mut aero::Scratch,
    range: Range<usize>,
    sink: &'a mut S,
}

impl<S: FnMut(usize, &SampleOut)> crate::simd::Kernel for SampleLoop<'_, '_, S> {
    type Out = Acc;
    #[inline(always)]
    fn run(self) -> Acc {
        sample_loop(self.cx, self.st, self.tb, self.sc, self.range, self.sink)
    }
}
