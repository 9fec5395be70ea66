//! qhull's precision constants, as qhull 2020.2 (the version MuJoCo 4.0.1 bundles) sets them for MuJoCo's
//! options `qhull Qt` on 3-d points: pre-merging with a zero centrum radius (qhull's `_pre-merge`,
//! `_zero-centrum`; no `C`, `A`, `V`, `U`, `W`, `Q` precision options), no joggle, no random perturbation, no
//! scaling.
//!
//! - [`maxmin`] is `qh_maxmin` (geom2_r.c): the extreme points of each coordinate, `qh.MAXabs_coord`,
//!   `qh.MAXsumcoord`, `qh.MAXwidth` and `qh.NEARzero`;
//! - [`Precision::new`] is `qh_detroundoff` (geom2_r.c) with `qh_distround`, from the defaults of
//!   `qh_initqhull_start2` (global_r.c: `qh.MINdenom_1`, `qh.premerge_centrum = 0`, `qh.premerge_cos =
//!   REALmax`, …) and the constants of user_r.h (`qh_RATIOnearinside`, `qh_WIDEcoplanar`).
//!
//! qhull prints the constants it derives (`Error-roundoff`, `_one-merge`, `Visible-distance`, …, to two
//! digits) with its trace option `T1`; the tests here check the arithmetic against values it printed.

/// qhull's `REALepsilon`, `REALmin` and `REALmax` (user_r.h, for `realT` = double).
const REAL_EPSILON: f64 = f64::EPSILON;
const REAL_MIN: f64 = f64::MIN_POSITIVE;
const REAL_MAX: f64 = f64::MAX;

/// user_r.h `qh_RATIOnearinside`.
const RATIO_NEARINSIDE: f64 = 5.0;
/// user_r.h `qh_WIDEcoplanar`.
const WIDE_COPLANAR: f64 = 6.0;

/// The extreme points of `qh_maxmin`: per coordinate k, the points of least (`[2k]`) and greatest (`[2k+1]`)
/// coordinate k, the first such point in point order (qhull's set of max and min points).
pub(crate) struct MaxMin {
    pub points: [usize; 6],
    /// `qh.MAXabs_coord`: the greatest |coordinate| among the extreme coordinates.
    pub max_abs_coord: f64,
    /// `qh.MAXsumcoord`: the sum over the coordinates of each one's greatest |extreme|.
    pub max_sum_coord: f64,
    /// `qh.MAXwidth`: the greatest extent along a coordinate axis.
    pub max_width: f64,
    /// `qh.NEARzero`: per coordinate, the pivot below which Gaussian elimination counts as singular.
    pub near_zero: [f64; 3],
}

/// qhull's `qh_maxmin` (geom2_r.c) for 3-d points (no `qh.GOODpoint`, no `Qbb` scaling). `points` must not be
/// empty.
pub(crate) fn maxmin(points: &[[f64; 3]]) -> MaxMin {
    let mut m = MaxMin {
        points: [0; 6],
        max_abs_coord: 0.0,
        max_sum_coord: 0.0,
        max_width: -REAL_MAX,
        near_zero: [0.0; 3],
    };
    for k in 0..3 {
        let (mut minimum, mut maximum) = (0usize, 0usize);
        for (i, p) in points.iter().enumerate() {
            if points[maximum][k] < p[k] {
                maximum = i;
            } else if points[minimum][k] > p[k] {
                minimum = i;
            }
        }
        let maxcoord = points[maximum][k].max(-points[minimum][k]);
        m.max_width = m.max_width.max(points[maximum][k] - points[minimum][k]);
        m.max_abs_coord = m.max_abs_coord.max(maxcoord);
        m.max_sum_coord += maxcoord;
        m.points[2 * k] = minimum;
        m.points[2 * k + 1] = maximum;
        // Golub & van Loan's bound for Gaussian elimination with complete pivoting, as qhull takes it
        m.near_zero[k] = 80.0 * m.max_sum_coord * REAL_EPSILON;
    }
    m
}

/// qhull's `qh_distround` (geom2_r.c) in 3-d: the greatest roundoff of a distance to a normalized hyperplane.
fn distround(maxabs: f64, maxsumabs: f64) -> f64 {
    let maxdistsum = (3.0_f64.sqrt() * maxabs).min(maxsumabs);
    REAL_EPSILON * (3.0 * maxdistsum * 1.01 + maxabs)
}

/// The precision constants qhull derives from the points (`qh_detroundoff`), under their qhull names.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Precision {
    /// `qh.MAXabs_coord`, `qh.MAXwidth`, `qh.NEARzero` (from [`maxmin`]).
    pub max_abs_coord: f64,
    pub max_width: f64,
    pub near_zero: [f64; 3],
    /// `qh.DISTround`: the roundoff of a distance computation ("Error-roundoff").
    pub dist_round: f64,
    /// `qh.MINdenom`, `qh.MINdenom_1`, `qh.MINdenom_1_2`, `qh.MINdenom_2`: the least safe denominators.
    pub min_denom: f64,
    pub min_denom_1: f64,
    pub min_denom_1_2: f64,
    pub min_denom_2: f64,
    /// `qh.ANGLEround`: the roundoff of an angle (a dot product of unit normals).
    pub angle_round: f64,
    /// `qh.premerge_centrum` / `qh.postmerge_centrum`: a centrum closer than this to a neighbour's hyperplane
    /// makes the facets coplanar (`C-0` plus roundoff).
    pub premerge_centrum: f64,
    pub postmerge_centrum: f64,
    /// `qh.ONEmerge`: the greatest vertex offset merging one pair of simplicial facets can make
    /// ("_one-merge").
    pub one_merge: f64,
    /// `qh.NEARinside` ("_near-inside"; used only for kept inside points, which MuJoCo does not keep).
    pub near_inside: f64,
    /// `qh.MINvisible`: a facet is visible from a point further above it than this ("Visible-distance").
    pub min_visible: f64,
    /// `qh.MAXcoplanar`: a point this close below a facet is coplanar with it ("U-max-coplanar").
    pub max_coplanar: f64,
    /// `qh.MINoutside`: a point this far above a facet is clearly outside it ("Width-outside").
    pub min_outside: f64,
    /// `qh.WIDEfacet`: facets wider than this are not tested for area ("_wide-facet").
    pub wide_facet: f64,
    /// Initial `qh.max_vertex` and `qh.min_vertex`.
    pub max_vertex: f64,
    pub min_vertex: f64,
}

impl Precision {
    /// qhull's `qh_detroundoff` (geom2_r.c) for MuJoCo's options, from `qh_maxmin`'s results.
    pub(crate) fn new(m: &MaxMin) -> Precision {
        let dim = 3.0_f64;
        let dist_round = distround(m.max_abs_coord, m.max_sum_coord);
        // qh_initqhull_start2: qh.MINdenom_1 = fmax_(1.0/REALmax, REALmin)
        let min_denom_1 = (1.0 / REAL_MAX).max(REAL_MIN);
        let min_denom = min_denom_1 * m.max_abs_coord;
        let min_denom_1_2 = (min_denom_1 * dim).sqrt();
        let min_denom_2 = min_denom_1_2 * m.max_abs_coord;
        let angle_round = 1.01 * dim * REAL_EPSILON;
        // premerge_cos and postmerge_cos stay REALmax (no angle option), so are not reduced by ANGLEround
        let premerge_centrum = 0.0 + 2.0 * dist_round;
        let postmerge_centrum = 0.0 + 2.0 * dist_round;
        // ONEmerge: maxangle = min(1, premerge_cos, postmerge_cos) = 1
        let maxangle: f64 = 1.0;
        let mut one_merge = dim.sqrt() * m.max_width * (1.0 - maxangle * maxangle).sqrt() + dist_round;
        one_merge = one_merge.max(dim * premerge_centrum + dist_round);
        one_merge = one_merge.max(dim * postmerge_centrum + dist_round);
        let near_inside = one_merge * RATIO_NEARINSIDE;
        // merging, 3-d: qh.MINvisible = qh.premerge_centrum
        let min_visible = premerge_centrum;
        let max_coplanar = min_visible;
        // !qh.APPROXhull, premerge_cos = REALmax
        let min_outside = 2.0 * min_visible;
        let wide_facet = min_outside
            .max(WIDE_COPLANAR * max_coplanar)
            .max(WIDE_COPLANAR * min_visible);
        Precision {
            max_abs_coord: m.max_abs_coord,
            max_width: m.max_width,
            near_zero: m.near_zero,
            dist_round,
            min_denom,
            min_denom_1,
            min_denom_1_2,
            min_denom_2,
            angle_round,
            premerge_centrum,
            postmerge_centrum,
            one_merge,
            near_inside,
            min_visible,
            max_coplanar,
            min_outside,
            wide_facet,
            max_vertex: dist_round,
            min_vertex: -dist_round,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `format!("{:.1e}")` of x, as C's `%2.2g` prints these magnitudes (two significant digits).
    fn g2(x: f64) -> String {
        format!("{x:.1e}")
    }

    /// The unit cube's corners and 5 inner points: qhull 2020.2 (`qhull Qt T1`, libmujoco 4.0.1's own
    /// qhull) printed "Error-roundoff 1.4e-15 _one-merge 9.7e-15 _near-inside 4.9e-14 Visible-distance 2.8e-15
    /// U-max-coplanar 2.8e-15 Width-outside 5.5e-15 _wide-facet 1.7e-14" and, for qh_maxmin, the
    /// nearzero 1.7764e-14 3.5527e-14 5.3291e-14 with min/max points p0 p4, p0 p2, p0 p1.
    #[test]
    fn constants_of_the_unit_cube_are_qhulls() {
        let mut pts: Vec<[f64; 3]> = Vec::new();
        for x in [0.0, 1.0] {
            for y in [0.0, 1.0] {
                for z in [0.0, 1.0] {
                    pts.push([x, y, z]);
                }
            }
        }
        pts.extend([
            [0.5, 0.25, 0.75],
            [0.1, 0.2, 0.3],
            [0.9, 0.8, 0.7],
            [0.3, 0.6, 0.9],
            [0.4, 0.4, 0.4],
        ]);
        let m = maxmin(&pts);
        assert_eq!(m.points, [0, 4, 0, 2, 0, 1]);
        let nz: Vec<String> = m.near_zero.iter().map(|x| format!("{x:.4e}")).collect();
        assert_eq!(nz, ["1.7764e-14", "3.5527e-14", "5.3291e-14"]);
        let p = Precision::new(&m);
        assert_eq!(g2(p.dist_round), "1.4e-15");
        assert_eq!(g2(p.one_merge), "9.7e-15");
        assert_eq!(g2(p.near_inside), "4.9e-14");
        assert_eq!(g2(p.min_visible), "2.8e-15");
        assert_eq!(g2(p.max_coplanar), "2.8e-15");
        assert_eq!(g2(p.min_outside), "5.5e-15");
        assert_eq!(g2(p.wide_facet), "1.7e-14");
        // exactly: DISTround = eps (3 sqrt 3 · 1.01 + 1), ONEmerge = 3 · 2 DISTround + DISTround
        assert_eq!(p.dist_round, f64::EPSILON * (3.0 * 3.0_f64.sqrt() * 1.01 + 1.0));
        assert_eq!(p.one_merge, 3.0 * (2.0 * p.dist_round) + p.dist_round);
        assert_eq!(p.min_denom_1, f64::MIN_POSITIVE);
    }

    /// The sum of the greatest extremes wins over sqrt(3) · MAXabs_coord when one axis dominates; the
    /// extremes' first occurrences are kept.
    #[test]
    fn distround_takes_the_smaller_bound() {
        let pts = [
            [-10.0, 0.0, 0.0],
            [10.0, 0.0, 0.0],
            [0.0, 0.1, 0.0],
            [0.0, 0.0, 0.1],
            [10.0, 0.1, 0.1],
        ];
        let m = maxmin(&pts);
        assert_eq!(m.points, [0, 1, 0, 2, 0, 3]);
        assert_eq!(m.max_abs_coord, 10.0);
        assert_eq!(m.max_sum_coord, 10.0 + 0.1 + 0.1);
        assert_eq!(m.max_width, 20.0);
        let p = Precision::new(&m);
        assert_eq!(p.dist_round, f64::EPSILON * (3.0 * (10.0 + 0.1 + 0.1) * 1.01 + 10.0));
    }
}
