//! Added mass (docs/model.md section 4): the strip sums of the two pitch forms.
use crate::strips::StripTable;

/// Which added-mass pitch term (docs/model.md section 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AddedMassPitch {
    /// `h alpha_h'' c^2`: potential-flow added mass of a plate pitching about its axis.
    PotentialFlow,
    /// `+ alpha_h'' c^3 / 4`, as the SI prints it.
    AsPrinted,
}

/// Added-mass force coefficient sums: the strip force is `k_i (-n)` with
/// `k_i = (pi rho/4) [ P r c^2 + Q (h c^2 | c^3/4) ] dr`, `P = phi'' sin a + phi' ah' cos a`,
/// `Q = ah''`. Returns `(sum k, sum r k, sum h k)` without the `pi rho / 4`.
pub fn added_mass_sums(
    tab: &StripTable, pterm: f64, qterm: f64, form: AddedMassPitch,
) -> (f64, f64, f64) {
    added_mass_from(&added_mass_moments(tab, form), pterm, qterm)
}

/// The strip moments [`added_mass_sums`] weights: `P`'s `sum r c^2 dr, sum r^2 c^2 dr,
/// sum h r c^2 dr`, then the form's `Q` moments (`sum h c^2 dr, sum h r c^2 dr, sum h^2 c^2 dr`
/// or the same of `c^3 / 4` in place of `h c^2`).
pub fn added_mass_moments(tab: &StripTable, form: AddedMassPitch) -> [f64; 6] {
    let m = &tab.am;
    let q = match form {
        AddedMassPitch::PotentialFlow => [m.hc2, m.hrc2, m.h2c2],
        AddedMassPitch::AsPrinted => [m.c3, m.rc3, m.hc3],
    };
    [m.rc2, m.r2c2, m.hrc2, q[0], q[1], q[2]]
}

/// [`added_mass_sums`] from its moments `m` ([`added_mass_moments`]): branch-free, for loops
/// that choose the form once.
#[inline(always)]
pub fn added_mass_from<T: crate::real::Real>(m: &[f64; 6], pterm: T, qterm: T) -> (T, T, T) {
    (pterm * m[0] + qterm * m[3], pterm * m[1] + qterm * m[4], pterm * m[2] + qterm * m[5])
}
